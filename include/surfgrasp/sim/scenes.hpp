// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: 2026 surfgrasp contributors
#pragma once

/// @file
/// Simulated table-top scenes (docs/sim.md): a table on four legs over a floor, 3-6 household
/// objects on it (the families of sim/objects.hpp) at least `min_gap` apart, seen by the simulated
/// Kinect v1 from a person's or a robot's height at the table's edge. Each scene comes with its
/// ground truth: every object's family, class, primitive parameters and pose, in the world frame
/// and the camera's.

#include <memory>
#include <string>
#include <vector>

#include "surfgrasp/sim/objects.hpp"
#include "surfgrasp/sim/scanned.hpp"

namespace surfgrasp::sim {

/// A scanned object that scenes may place: its surface and its class.
struct SceneMesh {
  std::string name;
  std::shared_ptr<const MeshSurface> surface{};
  PrimitiveClass cls = PrimitiveClass::box;  ///< the label, or an "other" object's nearest primitive
  bool other = false;                        ///< none of the three
};

/// The scanned objects of the catalogue in `dir` as scene meshes; "other" ones too when
/// `with_other`. Fails, naming the file, when the catalogue or a mesh does not read.
io::IoResult load_scene_meshes(const std::string& dir, bool with_other, std::vector<SceneMesh>& out);

struct TableSceneParams {
  int min_objects = 3;
  int max_objects = 6;
  /// Families to draw from (names of object_families()); empty: every family with `in_scenes`.
  std::vector<std::string> families{};
  /// Scanned objects to place too: each object is one of them with probability `mesh_fraction`
  /// (upright, or lying one time in three), else of a family. Empty: families only, and the
  /// scenes are what they were without this field.
  std::vector<SceneMesh> meshes{};
  double mesh_fraction = 0.5;
  double min_gap = 0.04;          ///< between the objects' footprints (m); the paper assumes 3 cm
  double table_height = 0.75;     ///< of the top above the floor (m)
  double min_distance = 0.9;      ///< camera to the middle of the table's object area (m)
  double max_distance = 1.3;
  double min_elevation = 0.55;    ///< camera elevation above the table plane seen from that middle (rad)
  double max_elevation = 0.9;
  PinholeCamera camera{};
  KinectNoise noise{};
  /// Draw each object's SurfaceMaterial, for the dark and specular dropouts: IR albedo
  /// log-uniform in [0.02, 0.9], and one object in four shiny (specular uniform in [0.3, 0.9]).
  /// The draws come from a stream of their own, so the scene is otherwise the same. Off: every
  /// object has the default (matte, light) material.
  bool varied_materials = false;
};

/// The ground truth of one object. "Primitive" means the shape a fit should find: a rounded box's
/// box, a solid of revolution's bounding cylinder (the widest radius of its profile, its whole
/// height: a bottle's neck included),
/// an ellipsoid's sphere of the mean radius.
struct ObjectTruth {
  Index family = -1;                                 ///< -1 for a scanned object
  Index mesh = -1;                                   ///< index into TableSceneParams::meshes, or -1
  bool other = false;                                ///< a scanned object that is none of the three
  PrimitiveClass cls = PrimitiveClass::box;
  Index shape = -1;                                  ///< index into TableScene::shapes
  Eigen::Vector3d center = Eigen::Vector3d::Zero();  ///< world frame (m)
  Eigen::Matrix3d axes = Eigen::Matrix3d::Identity();  ///< columns; a cylinder's axis is column 2
  Eigen::Vector3d dimensions = Eigen::Vector3d::Zero();  ///< full sizes along the axes (m)
  double radius = 0.0;                               ///< spheres and cylinders (m)
  Index visible_points = 0;                          ///< pixels of the frame that see it
};

struct TableScene {
  std::vector<Shape> shapes;          ///< table top, legs, floor, then the objects
  std::vector<ObjectTruth> objects;
  Eigen::Isometry3d T_world_camera = Eigen::Isometry3d::Identity();
  DepthFrame frame;                   ///< organized, camera frame
};

/// The name of a scene object: its family's, or its scanned mesh's.
std::string object_name(const TableSceneParams& params, const ObjectTruth& truth);

/// Which object of `scene` a set of its frame's pixels (a cluster's indices, say) sees.
struct TruthMatch {
  Index object = -1;    ///< into TableScene::objects; -1 when most pixels see no object (the table, nothing)
  Index votes = 0;      ///< pixels on the most-seen shape
  Index runner_up = 0;  ///< pixels on the next most-seen shape, an object or not
};

/// The shape most of `pixels` (indices into scene.frame) hit, and the object it is. Indices
/// outside the frame are not counted.
TruthMatch match_truth(const TableScene& scene, const std::vector<Index>& pixels);

/// Draw and render one scene; `seed` fixes everything.
/// @return ok; invalid_argument for bad parameters or an unknown family name; degenerate when the
/// objects could not be placed apart (too many, too big)
Status make_table_scene(std::uint64_t seed, const TableSceneParams& params, TableScene& out);

/// The ground truth's primitive of one object shape (see ObjectTruth), world frame. A mesh knows no
/// class: its truth is its axis-aligned bounds (in its own frame) as a box, with the radius of its
/// cross-section (half the mean of the x and y sizes), and the caller sets the class it knows.
ObjectTruth primitive_truth(const Shape& shape);

}  // namespace surfgrasp::sim
