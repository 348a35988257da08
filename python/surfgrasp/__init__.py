# SPDX-License-Identifier: MIT
# SPDX-FileCopyrightText: 2026 surfgrasp contributors
"""surfgrasp: surface geometry of point clouds for grasping.

Points are numpy arrays of shape (N, 3) or organized (H, W, 3), float32 or float64, in metres;
a float array whose rows are evenly spaced is read in place, without a copy (points_view says
whether one was made). Results are numpy arrays, NaN where a value is undefined, with a status.
docs/python.md is the guide:

    import surfgrasp as sg
    cloud = sg.read_cloud("frame.pcd")
    result = sg.Pipeline(arm="jaco2").process(cloud)
    for obj in result.objects:
        print(obj.cls, obj.scores, obj.primitive)
"""
from ._core import (CLASSES, SCENE_COLOURS, Box, Classification, Cloud, Curvatures, Cylinder, Descriptor, Fit, Grasp,
                    IntentEstimate, IntentFilter, Normals, Pipeline, Plane, Pose, Rsd, SceneObject,
                    SceneResult, Sphere, UnitsCheck, __version__, check_units, classify, describe,
                    estimate_normals, estimate_rsd,
                    fit_box, fit_cylinder, fit_plane, fit_sphere, json_line, points_view, principal_curvatures,
                    read_cloud, valid_points, write_cloud)

__all__ = [
    "CLASSES", "SCENE_COLOURS", "Box", "Classification", "Cloud", "Curvatures", "Cylinder", "Descriptor", "Fit", "Grasp",
    "IntentEstimate", "IntentFilter", "Normals", "Pipeline", "Plane", "Pose", "Rsd", "SceneObject",
    "SceneResult", "Sphere", "UnitsCheck", "__version__", "check_units", "classify", "describe",
    "estimate_normals", "estimate_rsd",
    "fit_box", "fit_cylinder", "fit_plane", "fit_sphere", "json_line", "points_view", "principal_curvatures",
    "read_cloud", "valid_points", "write_cloud",
]
