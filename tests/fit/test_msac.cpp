// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: 2026 surfgrasp contributors
// The generic MSAC loop (fit/ransac.hpp) with a model plug-in of the test's own, a 2D line: it
// finds the line among outliers, counts its inliers, stops early, scores a strided subset of a
// large input, takes a plug-in's own score() for the generic loop's, and reports too few points
// and degenerate samples.

#include <cmath>
#include <vector>

#include "support/catch.hpp"
#include "surfgrasp/fit/ransac.hpp"

using namespace surfgrasp;

namespace {

// y = a x + b through two points; the residual is the distance to the line.
struct Line {
  double a = 0.0, b = 0.0;
};

struct LinePlugin {
  using Model = Line;
  static constexpr int kSampleSize = 2;
  const std::vector<Eigen::Vector2d>& pts;
  mutable int hypotheses = 0;

  bool hypothesis(const Index* s, Line& out) const {
    ++hypotheses;
    const Eigen::Vector2d p = pts[std::size_t(s[0])], q = pts[std::size_t(s[1])];
    if (std::abs(q.x() - p.x()) < 1e-12) return false;  // vertical or coincident: degenerate
    out.a = (q.y() - p.y()) / (q.x() - p.x());
    out.b = p.y() - out.a * p.x();
    return true;
  }
  double residual(const Line& m, Index i) const {
    const Eigen::Vector2d p = pts[std::size_t(i)];
    return std::abs(m.a * p.x() - p.y() + m.b) / std::sqrt(m.a * m.a + 1.0);
  }
};

// The same, with the optional fast scorer: the generic loop's terms, summed in order.
struct ScoringLinePlugin : LinePlugin {
  mutable std::vector<Index> prepared;
  void prepare(Span<const Index> scored) const { prepared.assign(scored.begin(), scored.end()); }
  double score(const Line& m, double t2, double bound, Index& inliers) const {
    double s = 0.0;
    inliers = 0;
    for (const Index i : prepared) {
      const double r = residual(m, i);
      if (r * r < t2) {
        s += r * r;
        ++inliers;
      } else {
        s += t2;
      }
      if (s >= bound) break;
    }
    return s;
  }
};

// n points on y = 0.5 x + 0.2 (jitter +-1 mm, x in [0, 1]) and `outliers` scattered over the square.
std::vector<Eigen::Vector2d> line_cloud(int n, int outliers, std::uint64_t seed) {
  Rng rng(seed);
  std::vector<Eigen::Vector2d> p;
  for (int i = 0; i < n; ++i) {
    const double x = rng.uniform(0.0, 1.0);
    p.emplace_back(x, 0.5 * x + 0.2 + rng.uniform(-0.001, 0.001));
  }
  for (int i = 0; i < outliers; ++i) p.emplace_back(rng.uniform(0.0, 1.0), rng.uniform(-1.0, 2.0));
  return p;
}

std::vector<Index> all_of(const std::vector<Eigen::Vector2d>& p) {
  std::vector<Index> idx(p.size());
  for (std::size_t i = 0; i < p.size(); ++i) idx[i] = Index(i);
  return idx;
}

}  // namespace

TEST_CASE("msac: a plug-in's line among 40 % outliers, its inliers, an early stop", "[fit][msac]") {
  const std::vector<Eigen::Vector2d> pts = line_cloud(300, 200, 3);
  const std::vector<Index> idx = all_of(pts);
  const LinePlugin plugin{pts};
  RansacParams prm;
  prm.threshold = 0.005;
  Line best;
  const MsacOutcome out = msac(plugin, Span<const Index>(idx), prm, best);
  REQUIRE(out.status == Status::ok);
  CHECK(best.a == Approx(0.5).margin(0.01));
  CHECK(best.b == Approx(0.2).margin(0.005));
  // Every line point is within 1 mm of the true line, so within 5 mm of a good hypothesis; an
  // outlier lands in the 1 cm band round it with probability about 1/150 each.
  CHECK(out.inliers >= 300);
  CHECK(out.inliers <= 310);
  // log(0.01) / log(1 - 0.6^2) = 10.3 hypotheses suffice: the minimum of 50 is drawn, not 2000.
  CHECK(out.iterations == prm.min_iterations);
  CHECK(plugin.hypotheses == out.iterations);
  // The same seed, the same answer; another seed, the same line.
  Line again;
  CHECK(msac(plugin, Span<const Index>(idx), prm, again).inliers == out.inliers);
  CHECK(again.a == best.a);
  prm.seed = 99;
  CHECK(msac(plugin, Span<const Index>(idx), prm, again).status == Status::ok);
  CHECK(again.a == Approx(0.5).margin(0.01));
}

TEST_CASE("msac: a plug-in's own score() gives the generic loop's model", "[fit][msac]") {
  const std::vector<Eigen::Vector2d> pts = line_cloud(200, 100, 4);
  const std::vector<Index> idx = all_of(pts);
  RansacParams prm;
  prm.threshold = 0.005;
  Line generic, scored;
  const MsacOutcome a = msac(LinePlugin{pts}, Span<const Index>(idx), prm, generic);
  const ScoringLinePlugin fast{{pts}, {}};
  const MsacOutcome b = msac(fast, Span<const Index>(idx), prm, scored);
  CHECK(fast.prepared.size() == idx.size());  // prepare() saw the candidates
  CHECK(a.inliers == b.inliers);
  CHECK(a.iterations == b.iterations);
  CHECK(generic.a == scored.a);
  CHECK(generic.b == scored.b);
}

TEST_CASE("msac: a large input is scored on an evenly strided subset", "[fit][msac]") {
  const std::vector<Eigen::Vector2d> pts = line_cloud(6000, 4000, 5);
  const std::vector<Index> idx = all_of(pts);
  RansacParams prm;
  prm.threshold = 0.005;
  prm.score_subset = 1000;
  const ScoringLinePlugin plugin{{pts}, {}};
  Line best;
  std::vector<Index> strided;
  const MsacOutcome out = msac(plugin, Span<const Index>(idx), prm, best, strided);
  REQUIRE(out.status == Status::ok);
  CHECK(plugin.prepared.size() == 1000);
  CHECK(strided.size() == 1000);
  for (std::size_t k = 0; k < strided.size(); ++k) CHECK(strided[k] == Index(k * 10));  // every 10th
  CHECK(out.inliers >= 600);  // the subset's: 600 line points of 1000
  CHECK(out.inliers <= 640);
  CHECK(best.a == Approx(0.5).margin(0.01));
}

TEST_CASE("msac: too few candidates, and samples that are all degenerate", "[fit][msac]") {
  const std::vector<Eigen::Vector2d> one{{0.1, 0.2}};
  const std::vector<Index> idx1{0};
  Line best;
  CHECK(msac(LinePlugin{one}, Span<const Index>(idx1), RansacParams{}, best).status == Status::too_few_points);
  // Points on a vertical line: every pair is degenerate, no hypothesis, no model.
  std::vector<Eigen::Vector2d> vertical;
  for (int i = 0; i < 20; ++i) vertical.emplace_back(0.3, 0.01 * i);
  const std::vector<Index> idx = all_of(vertical);
  RansacParams prm;
  prm.max_iterations = 100;
  const LinePlugin plugin{vertical};
  const MsacOutcome out = msac(plugin, Span<const Index>(idx), prm, best);
  CHECK(out.status == Status::degenerate);
  CHECK(out.iterations == 100);
  CHECK(out.inliers == 0);
}
