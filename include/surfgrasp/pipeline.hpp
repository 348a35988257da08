// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: 2026 surfgrasp contributors
#pragma once

/// @file
/// The whole chain as one object, configured once and fed frame after frame (docs/pipeline.md):
/// support plane -> clusters -> features -> labels -> descriptor -> class -> fit -> grasps ->
/// ranking -> selection. A Pipeline keeps its results and every stage's working memory between
/// frames: once they have grown to the largest frame seen, a serial frame allocates nothing (with
/// scene.execution on threads, each cluster's normals start threads: a few allocations; the test
/// `pipeline: no allocation in steady state` counts operator new and malloc; bench/bench_pipeline
/// reports the count per frame).

#include <cstdint>

#include "surfgrasp/scene_grasps.hpp"
#include "surfgrasp/scene/table_top.hpp"

namespace surfgrasp {

/// The scene's kd-trees (normals and clusters off the image grid) are surfgrasp's own
/// (NeighborBackend::native), not the default cell grid: a per-point pass over the grid reserves
/// its block of cells per call (three allocations), and nanoflann 1.4.3 frees and reallocates its
/// node pool on every build. Either may be set, at the cost of a few allocations per cluster. The
/// grasps' collision test makes single queries only, which allocate nothing on the grid: it gets
/// the grid (an O(N) build).
struct PipelineParams {
  PipelineParams() { scene.tree = NeighborBackend::native; grasps.tree = NeighborBackend::cells; }
  SceneParams scene{};
  GraspPlanParams grasps{};
  bool plan_grasps = true;  ///< false: stop after the scene (objects, classes, fits, poses)
};

/// Wall time of each stage of the last frame (ms, single-threaded): the scene stage's own split
/// (support plane, clusters, features, classify, fit and its total), then the grasps.
struct PipelineTiming {
  SceneTiming scene{};
  double grasps = 0.0;  ///< candidates, collision tests, IK, kappa, selection
  double total = 0.0;   ///< the whole process() call
};

template <class Scalar>
class Pipeline {
 public:
  /// The arm is copied; `params` are checked by the first process().
  explicit Pipeline(const SerialChain& arm) : arm_(arm) {}
  Pipeline(const SerialChain& arm, const PipelineParams& params) : arm_(arm), params_(params) {}

  /// Run the chain on one frame: `points` organized as width x height (the image-grid paths), or
  /// width = height = 0 for an unorganized cloud.
  /// @return ok; invalid_argument (the size disagrees with width x height, or bad parameters); the
  /// support plane's status when the frame has no table (then scene().objects is empty).
  Status process(PointSpan<Scalar> points, Index width, Index height);

  const SceneResult& scene() const noexcept { return scene_; }
  const GraspPlan& plan() const noexcept { return plan_; }
  /// The autonomous choice of the last frame, or nullptr.
  const RankedGrasp* selected() const noexcept { return plan_.selected(); }
  /// The object the selected grasp is for, or nullptr.
  const SceneObject* selected_object() const noexcept {
    return plan_.selected_object < 0 ? nullptr : &scene_.objects[static_cast<std::size_t>(plan_.selected_object)];
  }
  const PipelineTiming& timing() const noexcept { return timing_; }
  std::int64_t frames() const noexcept { return frames_; }
  const SerialChain& arm() const noexcept { return arm_; }
  const PipelineParams& params() const noexcept { return params_; }

 private:
  SerialChain arm_;
  PipelineParams params_;
  SceneWorkspace<Scalar> scene_ws_;
  GraspWorkspace<Scalar> grasp_ws_;
  SceneResult scene_;
  GraspPlan plan_;
  PipelineTiming timing_;
  std::int64_t frames_ = 0;
};

extern template class Pipeline<float>;
extern template class Pipeline<double>;

}  // namespace surfgrasp
