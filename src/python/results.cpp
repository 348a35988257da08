// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: 2026 surfgrasp contributors
#include "results.hpp"

#include <pybind11/eigen.h>
#include <pybind11/stl.h>

#include "bindings.hpp"
#include "surfgrasp/scene_ply.hpp"

namespace surfgrasp::python {

Eigen::Isometry3d GraspOut::pose() const { return grasp_frame(g.grasp); }

SceneOut scene_out(const SceneResult& scene, const GraspPlan& plan, const PipelineTiming& timing, py::object points,
                   const SerialChain& arm, bool camera_pose_default) {
  SceneOut out;
  out.scene = scene;
  out.objects.reserve(scene.objects.size());
  for (std::size_t k = 0; k < scene.objects.size(); ++k) {
    ObjectOut o{scene.objects[k], {}};
    if (k < plan.ranked.size())
      for (const RankedGrasp& g : plan.ranked[k]) o.grasps.push_back(GraspOut{g});
    out.objects.push_back(std::move(o));
  }
  out.plan = plan;
  out.selected_object = plan.selected_object;
  out.selected_grasp = plan.selected_grasp;
  out.camera_pose = plan.T_base_camera;
  out.camera_pose_default = camera_pose_default;
  out.arm = arm.name;
  out.timing = timing;
  out.points = std::move(points);
  return out;
}

namespace {

// Write the scene in 3-D (scene_ply.hpp) to `path` (str, bytes or os.PathLike).
void to_ply(const SceneOut& s, py::handle path) {
  const std::string p = py::bytes(py::module_::import("os").attr("fsencode")(path));
  const Points pts = points_from(s.points, "points");
  io::IoResult r;
  dispatch(pts, [&](auto tag) {
    py::gil_scoped_release unlocked;
    r = write_ply_mesh(p, scene_mesh(pts.span<decltype(tag)>(), s.scene, s.plan));
  });
  if (!r) raise_value_error(r.message);
}

Eigen::Vector4d wxyz(const Eigen::Quaterniond& q) { return {q.w(), q.x(), q.y(), q.z()}; }

Eigen::Matrix4d matrix_of(const Eigen::Isometry3d& T) { return T.matrix(); }

py::object fitted_primitive(const SceneObject& o) {
  if (o.fit_status != Status::ok) return py::none();
  switch (o.cls) {
    case PrimitiveClass::sphere: return py::cast(o.sphere);
    case PrimitiveClass::cylinder: return py::cast(o.cylinder);
    case PrimitiveClass::box: break;
  }
  return py::cast(o.box);
}

void bind_grasp(py::module_& m) {
  py::class_<GraspOut>(m, "Grasp", "A ranked grasp: pose in the cloud's frame, opening, and the arm's verdict.")
      .def_property_readonly("type", [](const GraspOut& g) { return to_string(g.g.grasp.type); })
      .def_property_readonly("position", [](const GraspOut& g) { return Eigen::Vector3d(g.g.grasp.position); })
      .def_property_readonly("orientation", [](const GraspOut& g) { return wxyz(g.g.grasp.orientation); }, "qw, qx, qy, qz")
      .def_property_readonly("approach", [](const GraspOut& g) { return Eigen::Vector3d(g.g.grasp.approach); })
      .def_property_readonly("closing", [](const GraspOut& g) { return Eigen::Vector3d(g.g.grasp.closing); })
      .def_property_readonly("width", [](const GraspOut& g) { return g.g.grasp.width; })
      .def_property_readonly("pregrasp", [](const GraspOut& g) { return Eigen::Vector3d(g.g.grasp.pregrasp); })
      .def_property_readonly("kappa", [](const GraspOut& g) { return g.g.kappa; })
      .def_property_readonly("reachable", [](const GraspOut& g) { return g.g.reachable; })
      .def_property_readonly("collision_free", [](const GraspOut& g) { return g.g.collision_free; })
      .def_property_readonly("ik_solutions", [](const GraspOut& g) { return g.g.solutions; })
      .def_property_readonly("base_position", [](const GraspOut& g) { return Eigen::Vector3d(g.g.base_position); })
      .def_property_readonly("base_orientation", [](const GraspOut& g) { return wxyz(g.g.base_orientation); })
      .def_property_readonly("matrix", [](const GraspOut& g) { return matrix_of(g.pose()); }, "4x4 gripper pose");
}

void bind_object(py::module_& m) {
  py::class_<ObjectPose>(m, "Pose", "An object's frame: position, orientation (qw, qx, qy, qz), full dimensions (m).")
      .def_readonly("position", &ObjectPose::center)
      .def_property_readonly("orientation", [](const ObjectPose& p) { return wxyz(p.orientation); })
      .def_readonly("dimensions", &ObjectPose::dimensions)
      .def_property_readonly("matrix", [](const ObjectPose& p) {
        Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
        T.linear() = p.orientation.normalized().toRotationMatrix();
        T.translation() = p.center;
        return matrix_of(T);
      });
  py::class_<ObjectOut>(m, "SceneObject", "One object on the table: its points, class, primitive, pose and grasps.")
      .def_property_readonly("id", [](const ObjectOut& o) { return o.o.id; })
      .def_property_readonly("indices", [](const ObjectOut& o) { return array_of(std::vector<Index>(o.o.indices)); },
                             "into the frame's points (row-major for an (H, W, 3) frame)")
      .def_property_readonly("centroid", [](const ObjectOut& o) { return o.o.centroid; })
      .def_property_readonly("cls", [](const ObjectOut& o) -> py::object {
        if (o.o.classification.status != Status::ok) return py::none();
        return py::str(to_string(o.o.cls));
      }, "box, cylinder or sphere: the class fitted (None when the cluster could not be described)")
      .def_property_readonly("mlp_cls", [](const ObjectOut& o) -> py::object {
        if (o.o.classification.status != Status::ok) return py::none();
        return py::str(to_string(o.o.classification.cls));
      })
      .def_property_readonly("scores", [](const ObjectOut& o) -> py::object {
        if (o.o.classification.status != Status::ok) return py::none();
        const auto& s = o.o.classification.scores;
        return array_of(std::vector<float>(s.begin(), s.end()));
      }, "the MLP's scores of box, cylinder, sphere")
      .def_property_readonly("veto", [](const ObjectOut& o) { return to_string(o.o.veto); })
      .def_property_readonly("plausible", [](const ObjectOut& o) { return o.o.plausible; })
      .def_property_readonly("confident", [](const ObjectOut& o) { return o.o.confident; })
      .def_property_readonly("fit_status", [](const ObjectOut& o) { return to_string(o.o.fit_status); })
      .def_property_readonly("primitive", [](const ObjectOut& o) { return fitted_primitive(o.o); })
      .def_property_readonly("pose", [](const ObjectOut& o) -> py::object {
        return o.o.fit_status == Status::ok ? py::cast(o.o.pose) : py::none();
      })
      .def_property_readonly("inliers", [](const ObjectOut& o) { return o.o.inliers; })
      .def_property_readonly("rms", [](const ObjectOut& o) { return o.o.rms; })
      .def_readonly("grasps", &ObjectOut::grasps, "ranked best first");
}

py::dict timing_of(const PipelineTiming& t) {
  py::dict d;
  d["support_plane"] = t.scene.support_plane;
  d["clusters"] = t.scene.clusters;
  d["features"] = t.scene.features;
  d["classify"] = t.scene.classify;
  d["fit"] = t.scene.fit;
  d["grasps"] = t.grasps;
  d["total"] = t.total;
  return d;
}

}  // namespace

void bind_results(py::module_& m) {
  bind_grasp(m);
  bind_object(m);
  py::class_<SceneOut>(m, "SceneResult", "One frame's table, objects and grasps.")
      .def_property_readonly("status", [](const SceneOut& s) { return to_string(s.scene.status); },
                             "ok, or why there is no support plane (the objects are empty then)")
      .def_property_readonly("plane", [](const SceneOut& s) { return s.scene.support.plane; })
      .def_property_readonly("plane_inliers", [](const SceneOut& s) { return array_of(std::vector<Index>(s.scene.support.inliers)); })
      .def_property_readonly("plane_rms", [](const SceneOut& s) { return s.scene.support.rms; })
      .def_property_readonly("plane_above", [](const SceneOut& s) { return s.scene.support.above.size(); },
                             "how many points stand on the plane (the objects' candidates)")
      .def_readonly("objects", &SceneOut::objects, "largest first")
      .def_property_readonly("selected", [](const SceneOut& s) -> py::object {
        if (s.selected_object < 0) return py::none();
        return py::cast(s.objects[static_cast<std::size_t>(s.selected_object)].grasps[static_cast<std::size_t>(s.selected_grasp)]);
      }, "the autonomous choice: the best collision-free reachable grasp, or None")
      .def_property_readonly("selected_object", [](const SceneOut& s) -> py::object {
        if (s.selected_object < 0) return py::none();
        return py::cast(s.objects[static_cast<std::size_t>(s.selected_object)], py::return_value_policy::copy);
      })
      .def_property_readonly("selection", [](const SceneOut& s) -> py::object {
        if (s.selected_object < 0) return py::none();
        return py::make_tuple(s.objects[static_cast<std::size_t>(s.selected_object)].o.id, s.selected_grasp);
      }, "(object id, index into its grasps) of the selected grasp, or None")
      .def_property_readonly("organized", [](const SceneOut& s) { return s.scene.organized; })
      .def_property_readonly("layout", [](const SceneOut& s) { return to_string(s.scene.layout); },
                             "invalid_argument: the width x height given is not the points' grid (analysed unorganized)")
      .def_property_readonly("camera_pose", [](const SceneOut& s) { return matrix_of(s.camera_pose); }, "T_base_camera, 4x4")
      .def_property_readonly("camera_orientation", [](const SceneOut& s) {
        return wxyz(Eigen::Quaterniond(s.camera_pose.linear()));
      }, "T_base_camera's rotation as qw, qx, qy, qz")
      .def_readonly("camera_pose_default", &SceneOut::camera_pose_default, "True: the arm's default mounting")
      .def_readonly("arm", &SceneOut::arm)
      .def_property_readonly("timing", [](const SceneOut& s) { return timing_of(s.timing); }, "ms per stage")
      .def_readonly("points", &SceneOut::points, "the frame's points")
      .def("to_ply", &to_ply, py::arg("path"),
           "Write the scene in 3-D as one PLY mesh: the points coloured by table, object and class, each primitive, "
           "the table's patch, a gripper at the selected grasp and thinner ones at the other feasible grasps.");
}

}  // namespace surfgrasp::python
