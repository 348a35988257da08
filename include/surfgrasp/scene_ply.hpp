// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: 2026 surfgrasp contributors
#pragma once

/// @file
/// A table-top result as one 3-D file (docs/scene.md, "The scene in 3-D"): the frame's points
/// coloured by what they are, each fitted primitive as a mesh in its class colour, the support
/// plane's patch, and a gripper at the selected grasp (thinner ones at the other feasible grasps).
/// One binary PLY of coloured vertices and triangles, which Open3D, MeshLab and Blender open;
/// `surfgrasp scene --ply`, `surfgrasp demo --ply` and the Python `SceneResult.to_ply` write it.

#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "surfgrasp/grasp/planner.hpp"
#include "surfgrasp/io/cloud.hpp"
#include "surfgrasp/scene/table_top.hpp"

namespace surfgrasp {

/// An 8-bit RGB colour.
struct Rgb8 {
  std::uint8_t r = 0, g = 0, b = 0;
  friend bool operator==(const Rgb8& a, const Rgb8& c) { return a.r == c.r && a.g == c.g && a.b == c.b; }
};

/// The colours of the scene file, fixed so that a reader can tell the parts apart.
namespace scene_colours {
inline constexpr Rgb8 table{150, 150, 150};           ///< the support plane's inlier points
inline constexpr Rgb8 faded{225, 225, 225};           ///< points that are neither table nor object
inline constexpr Rgb8 plane_patch{105, 105, 105};     ///< the support plane's patch under the objects
inline constexpr Rgb8 box{214, 39, 40};               ///< box primitives (their points: the tint below)
inline constexpr Rgb8 cylinder{31, 119, 180};
inline constexpr Rgb8 sphere{255, 127, 14};
inline constexpr Rgb8 unclassified{148, 103, 189};    ///< points of an object that could not be described
inline constexpr Rgb8 selected_gripper{44, 160, 44};  ///< the gripper at the selected grasp
inline constexpr Rgb8 other_gripper{152, 223, 138};   ///< thinner grippers at the other feasible grasps
}  // namespace scene_colours

/// The colour of a primitive of class `c`.
Rgb8 class_colour(PrimitiveClass c) noexcept;
/// The colour of the points of an object of class `c`: its class colour halfway to white.
Rgb8 class_point_colour(PrimitiveClass c) noexcept;

/// Coloured vertices and triangles (indices into the vertices).
struct SceneMesh {
  std::vector<Eigen::Vector3f> vertices;
  std::vector<Rgb8> colours;  ///< one per vertex
  std::vector<std::array<std::uint32_t, 3>> faces;
  Index cloud_vertices = 0;   ///< the first ones: the frame's measured points, in their order, unconnected
};

/// What scene_mesh draws besides the points.
struct SceneMeshParams {
  GripperModel gripper{};      ///< the planner's (GraspParams::gripper)
  double other_gripper_scale = 0.4;  ///< the other feasible grasps' fingers and palm, this thick
  int segments = 32;           ///< around a cylinder or a sphere
};

/// The mesh of a table-top result: `points` are the frame the scene was computed on (its measured
/// points become the first vertices: NaN and (0, 0, 0) ones are left out), `plan` its grasps
/// (ranked per object, as Pipeline::plan() or plan_scene_grasps give them).
template <class Scalar>
SceneMesh scene_mesh(PointSpan<Scalar> points, const SceneResult& scene, const GraspPlan& plan,
                     const SceneMeshParams& params = {});

/// Write `mesh` as a binary little-endian PLY (vertex: float x y z, uchar red green blue; face: a
/// list of three int indices). The message names the file and the reason when it cannot be
/// written.
io::IoResult write_ply_mesh(const std::string& path, const SceneMesh& mesh);

extern template SceneMesh scene_mesh<float>(PointSpan<float>, const SceneResult&, const GraspPlan&, const SceneMeshParams&);
extern template SceneMesh scene_mesh<double>(PointSpan<double>, const SceneResult&, const GraspPlan&, const SceneMeshParams&);

}  // namespace surfgrasp
