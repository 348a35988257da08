// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: 2026 surfgrasp contributors
// Intent inference on synthetic operator trajectories: approaching one grasp, changing course to
// another, with noise (the estimate settles and does not flicker); the paper's nearest-and-aligned
// rule; no allocation per update.

#include <cmath>

#define SURFGRASP_ALLOC_GUARD_DEFINE
#include "support/alloc_guard.hpp"
#include "support/catch.hpp"
#include "surfgrasp/grasp/intent.hpp"
#include "surfgrasp/sim/random.hpp"

using namespace surfgrasp;

namespace {

Eigen::Isometry3d pose(const Eigen::Vector3d& p, double yaw = 0.0) {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = (Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()) * Eigen::AngleAxisd(constants::pi<double>, Eigen::Vector3d::UnitX()))
                   .toRotationMatrix();  // pointing down
  T.translation() = p;
  return T;
}

// Three grasps 20 cm apart on a table, approached from above.
std::vector<Eigen::Isometry3d> goals() {
  return {pose({0.4, -0.2, 0.1}, 0.0), pose({0.4, 0.0, 0.1}, 0.5), pose({0.4, 0.2, 0.1}, 1.0)};
}

// A straight path of `steps` poses from a to b with Gaussian jitter.
std::vector<Eigen::Vector3d> path(const Eigen::Vector3d& a, const Eigen::Vector3d& b, int steps, double noise,
                                  sim::Rng& rng) {
  std::vector<Eigen::Vector3d> out;
  for (int k = 0; k <= steps; ++k) {
    const double t = double(k) / steps;
    out.push_back(a + t * (b - a) + noise * Eigen::Vector3d(rng.gaussian(), rng.gaussian(), rng.gaussian()));
  }
  return out;
}

}  // namespace

TEST_CASE("intent: an operator heading for one grasp", "[grasp][intent]") {
  sim::Rng rng(1);
  for (int target = 0; target < 3; ++target) {
    IntentFilter f(goals());
    const Eigen::Vector3d start(0.0, 0.0, 0.4);
    const auto pts = path(start, goals()[static_cast<std::size_t>(target)].translation(), 60, 0.002, rng);
    int switches = 0;
    Index last = -1;
    Index settled_at = -1;
    for (std::size_t k = 0; k < pts.size(); ++k) {
      const auto e = f.update(pose(pts[k]));
      if (e.goal != last && last >= 0) ++switches;
      last = e.goal;
      if (e.goal == target && settled_at < 0) settled_at = static_cast<Index>(k);
      if (e.goal != target) settled_at = -1;
    }
    CAPTURE(target, settled_at, switches);
    CHECK(f.estimate().goal == target);
    CHECK(f.estimate().confidence > 0.9);
    CHECK(settled_at >= 0);
    CHECK(settled_at <= 30);  // known by half way
    CHECK(switches <= 2);
    CHECK(f.estimate().nearest == target);  // at the end the paper's rule agrees
  }
}

TEST_CASE("intent: the operator changes course; noise does not make it flicker", "[grasp][intent]") {
  sim::Rng rng(2);
  IntentFilter f(goals());
  const Eigen::Vector3d start(0.0, -0.1, 0.4);
  const Eigen::Vector3d midway = 0.5 * (start + goals()[0].translation());
  auto first = path(start, midway, 30, 0.003, rng);
  auto second = path(midway, goals()[2].translation(), 60, 0.003, rng);
  int switches = 0;
  Index last = -1;
  for (const auto& p : first) {
    const auto e = f.update(pose(p));
    if (last >= 0 && e.goal != last) ++switches;
    last = e.goal;
  }
  CHECK(f.estimate().goal == 0);
  for (const auto& p : second) {
    const auto e = f.update(pose(p));
    if (last >= 0 && e.goal != last) ++switches;
    last = e.goal;
  }
  CHECK(f.estimate().goal == 2);
  CHECK(f.estimate().confidence > 0.9);
  CHECK(switches <= 3);  // 0, perhaps 1 on the way past it, then 2

  // Hovering with noise near the middle of nowhere: the estimate does not flicker.
  IntentFilter g(goals());
  int flips = 0;
  last = -1;
  for (int k = 0; k < 200; ++k) {
    const Eigen::Vector3d p = Eigen::Vector3d(0.1, 0.0, 0.4) + 0.003 * Eigen::Vector3d(rng.gaussian(), rng.gaussian(), rng.gaussian());
    const auto e = g.update(pose(p));
    if (last >= 0 && e.goal != last) ++flips;
    last = e.goal;
  }
  CHECK(flips <= 10);
}

TEST_CASE("intent: the paper's rule, resets, bad poses, no allocation per update", "[grasp][intent]") {
  SURFGRASP_CHECK_ALLOCATION_COUNTER();
  const auto gs = goals();
  CHECK(nearest_aligned_goal(gs, pose({0.41, 0.19, 0.12}, 1.0)) == 2);
  // Equidistant from goals 0 and 1: the better aligned one wins.
  CHECK(nearest_aligned_goal(gs, pose({0.4, -0.1, 0.1}, 0.5)) == 1);
  CHECK(nearest_aligned_goal({}, pose({0, 0, 0})) == -1);
  IntentFilter f(gs);
  (void)f.update(pose({0.0, 0.0, 0.4}));
  Eigen::Isometry3d bad = pose({0, 0, 0});
  bad.translation().x() = std::nan("");
  const auto before = f.estimate();
  CHECK(f.update(bad).goal == before.goal);
  double sum = 0.0;
  for (const double b : f.belief()) sum += b;
  CHECK(sum == Approx(1.0));
  f.reset();
  CHECK(f.estimate().goal == -1);
  {
    test::AllocGuard guard;
    for (int k = 0; k < 100; ++k) (void)f.update(pose({0.004 * k, 0.0, 0.4}));
    CHECK(guard.count() == 0);
  }
  IntentFilter empty({});
  CHECK(empty.update(pose({0, 0, 0})).goal == -1);
}
