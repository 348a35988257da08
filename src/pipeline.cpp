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
  const bool organized = width > 0 && height > 0;
  if (width < 0 || height < 0 || (organized && width * height != static_cast<Index>(points.cols())) ||
      (width == 0) != (height == 0)) {
    scene_ = SceneResult{};
    scene_.status = Status::invalid_argument;
    plan_ = GraspPlan{};
    plan_.status = Status::invalid_argument;
    return Status::invalid_argument;
  }
  scene_ = analyze_table_top(points, width, height, params_.scene);
  timing_.scene = scene_.timing;
  if (params_.plan_grasps) {
    plan_ = plan_grasps(scene_, points, arm_, params_.grasps);
    timing_.grasps = plan_.ms;
  } else {
    plan_ = GraspPlan{};
    plan_.status = scene_.status;
    plan_.ranked.resize(scene_.objects.size());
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
