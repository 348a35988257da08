// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: 2026 surfgrasp contributors
// What Pipeline.process returns: copies of the frame's scene and plan, which stay valid after the
// next frame (the Pipeline's own results are overwritten by it).
#pragma once

#include <Eigen/Geometry>

#include <string>
#include <vector>

#include "arrays.hpp"
#include "surfgrasp/pipeline.hpp"

namespace surfgrasp::python {

/// One ranked grasp (RankedGrasp), in the cloud's frame; base_* in the arm's base frame.
struct GraspOut {
  RankedGrasp g;
  Eigen::Isometry3d pose() const;  ///< the gripper frame at the grasp point
};

struct ObjectOut {
  SceneObject o;
  std::vector<GraspOut> grasps;  ///< best first
};

struct SceneOut {
  SceneResult scene;
  GraspPlan plan;
  std::vector<ObjectOut> objects;
  int selected_object = -1;  ///< index into objects
  int selected_grasp = -1;
  Eigen::Isometry3d camera_pose = Eigen::Isometry3d::Identity();  ///< T_base_camera
  bool camera_pose_default = true;  ///< the arm's default mounting (no camera_pose was given)
  std::string arm;
  PipelineTiming timing{};
  py::object points;  ///< the frame it was computed on (for to_ply)
};

SceneOut scene_out(const SceneResult& scene, const GraspPlan& plan, const PipelineTiming& timing, py::object points,
                   const SerialChain& arm, bool camera_pose_default);
void bind_results(py::module_& m);

}  // namespace surfgrasp::python
