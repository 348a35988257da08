// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: 2026 surfgrasp contributors
#include "surfgrasp/sim/dataset.hpp"

namespace surfgrasp::sim {
namespace {

// SplitMix64 finaliser: one well-mixed seed per (data-set seed, family, distance, view).
std::uint64_t mix(std::uint64_t x) {
  x += 0x9e3779b97f4a7c15ULL;
  x = (x ^ (x >> 30)) * 0xbf58476d1ce4e5b9ULL;
  x = (x ^ (x >> 27)) * 0x94d049bb133111ebULL;
  return x ^ (x >> 31);
}

}  // namespace

std::vector<DatasetSample> make_dataset(const DatasetParams& params, const DescriptorSettings& settings,
                                        Index& failed, const std::function<void(Index, Index)>& progress) {
  std::vector<DatasetSample> out;
  failed = 0;
  const auto families = object_families();
  const Index total = static_cast<Index>(families.size() * params.distances.size()) * std::max(params.views, 0);
  Index done = 0;
  ClusterDescriber<float> describer;
  ObjectCapture cap;
  for (std::size_t f = 0; f < families.size(); ++f) {
    for (std::size_t di = 0; di < params.distances.size(); ++di) {
      for (int v = 0; v < params.views; ++v) {
        const std::uint64_t seed = mix(mix(mix(params.seed) ^ f) ^ (di << 20) ^ static_cast<std::uint64_t>(v));
        Rng rng(seed);
        View view;
        view.distance = params.distances[di];
        view.elevation = rng.uniform(params.min_elevation, params.max_elevation);
        view.azimuth = rng.uniform(0.0, 2.0 * 3.141592653589793);
        DatasetSample s;
        s.family = static_cast<Index>(f);
        s.cls = families[f].cls;
        s.held_out = families[f].held_out;
        s.distance = view.distance;
        s.view = view;
        s.seed = rng.next();
        if (capture_object(s.family, view, s.seed, params.capture, cap) == Status::ok &&
            describer.describe(make_point_span(cap.cluster), settings, s.grsd, s.gpcsd) == Status::ok) {
          s.points = static_cast<Index>(cap.cluster.cols());
          out.push_back(s);
        } else {
          ++failed;
        }
        if (progress) progress(++done, total);
      }
    }
  }
  return out;
}

}  // namespace surfgrasp::sim
