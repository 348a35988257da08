// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: 2026 surfgrasp contributors
#include "surfgrasp/pipeline.hpp"

#include <chrono>

namespace surfgrasp {

template <class Scalar>
Status Pipeline<Scalar>::process(PointSpan<Scalar> points, Index width, Index height) {
  const auto t0 = std::chrono::steady_clock::now();
  ++frames_;
  timing_ = PipelineTiming{};
  // A bad frame or bad parameters: the scene says invalid_argument, and the plan follows it.
  analyze_table_top(points, width, height, params_.scene, scene_ws_, scene_);
  timing_.scene = scene_.timing;
  if (params_.plan_grasps) {
    plan_grasps(scene_, points, arm_, params_.grasps, grasp_ws_, plan_);
    timing_.grasps = plan_.ms;
  } else {
    reset(plan_, scene_.objects.size(), grasp_ws_.spare, scene_.status);
  }
  timing_.total = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  if (scene_.status != Status::ok) return scene_.status;
  return plan_.status;
}

template class Pipeline<float>;
#if SURFGRASP_WITH_DOUBLE
template class Pipeline<double>;
#endif

}  // namespace surfgrasp
