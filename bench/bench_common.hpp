// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: 2026 surfgrasp contributors
#pragma once
// Benchmark inputs shared by the benches and the PCL peer: the same seeded clouds.

#include <algorithm>
#include <chrono>
#include <limits>
#include <memory>
#include <vector>

#include "surfgrasp/sim/kinect.hpp"

namespace surfgrasp::bench {

/// `n` points on a scene of a sphere, a cylinder and a box (surface density like a Kinect at
/// ~1 m is reached by scaling the shapes with n), seeded, 0.5 mm noise.
inline Matrix3Xf bench_cloud(Index n, std::uint64_t seed = 1) {
  // Keep the density ~ 2.5e5 points/m^2 (Kinect at 1 m: 2 mm pixels) whatever n: scale the
  // shapes so their total area is n / 2.5e5.
  const double area_needed = static_cast<double>(n) / 2.5e5;
  const double base_area = sim::Shape::sphere(0.1).area() + sim::Shape::cylinder(0.06, 0.3).area() +
                           sim::Shape::box(0.3, 0.2, 0.25).area();
  const double s = std::sqrt(area_needed / base_area);
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  sim::Rng rng(seed);
  Matrix3Xf out(3, n);
  const sim::Shape shapes[3] = {sim::Shape::sphere(0.1 * s, T),
                                sim::Shape::cylinder(0.06 * s, 0.3 * s, true, T),
                                sim::Shape::box(0.3 * s, 0.2 * s, 0.25 * s, T)};
  Index done = 0;
  for (int k = 0; k < 3; ++k) {
    const Index count = k == 2 ? n - done : static_cast<Index>(n * shapes[k].area() / (base_area * s * s));
    sim::SurfaceSample smp = sim::sample_surface(shapes[k], count, 0.0005, rng);
    smp.points.colwise() += Eigen::Vector3d(0.5 * k * s, 0.0, 1.0);
    out.middleCols(done, count) = smp.points.cast<float>();
    done += count;
  }
  return out;
}

/// One fixture per cloud size, built on first use and kept for the process (Fixture(n) builds it).
template <class Fixture>
Fixture& cached_fixture(Index n) {
  static std::vector<std::unique_ptr<Fixture>> cache;
  for (auto& f : cache)
    if (f->pts.cols() == n) return *f;
  cache.push_back(std::make_unique<Fixture>(n));
  return *cache.back();
}

/// Best (smallest) wall-clock time of `reps` runs of f, in ms (the peer benches' clock).
template <class F>
double best_ms(int reps, F&& f) {
  double best = std::numeric_limits<double>::infinity();
  for (int r = 0; r < reps; ++r) {
    const auto t0 = std::chrono::steady_clock::now();
    f();
    best = std::min(best, std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count());
  }
  return best;
}

}  // namespace surfgrasp::bench
