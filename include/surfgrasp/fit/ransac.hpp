// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: 2026 surfgrasp contributors
#pragma once

/// @file
/// A generic RANSAC with MSAC scoring (Torr & Zisserman 2000): hypotheses from random minimal
/// samples, each scored by sum_i min(r_i^2, t^2) over the candidates (inliers count by how well
/// they fit, outliers by a constant), the best kept; the number of hypotheses adapts to the
/// best inlier ratio w found so far, stopping once log(1 - confidence) / log(1 - w^s) have been
/// drawn (s the sample size), or at max_iterations.
///
/// A model plug-in provides:
///   using Model = ...;
///   static constexpr int kSampleSize = s;
///   bool hypothesis(const Index* sample, Model& out) const;  // false: degenerate sample
///   double residual(const Model& m, Index i) const;          // geometric distance, >= 0
/// and may reject a point outright by returning +inf.
///
/// A plug-in may also provide, for speed, both of
///   void prepare(Span<const Index> scored) const;  // the candidates every hypothesis is scored on
///   double score(const Model& m, double t2, double bound, Index& inliers) const;
/// score() returns the sum of the terms the generic loop below adds over the prepared candidates,
/// with their inlier count, when that sum is under `bound` (in any fixed grouping of its own: the
/// cylinder's adds four interleaved partial sums, so its total can differ from the generic loop's
/// in the last bits); any value at or above `bound` otherwise (the hypothesis loses).
///
/// With more candidates than RansacParams::score_subset, hypotheses are drawn from and scored on an
/// evenly strided subset of that size (MsacOutcome::inliers then counts the subset's); the caller
/// selects and refines on all of them.

#include <cmath>
#include <limits>
#include <type_traits>
#include <utility>
#include <vector>

#include "surfgrasp/fit/primitives.hpp"
#include "surfgrasp/core/random.hpp"

namespace surfgrasp {

struct MsacOutcome {
  Status status = Status::ok;  ///< ok; too_few_points (fewer candidates than a sample); degenerate
  int iterations = 0;          ///< hypotheses drawn (degenerate samples included)
  Index inliers = 0;           ///< candidates within the threshold of the best model
};

/// `strided` holds the subset between calls (its capacity is kept: nothing is allocated once it has
/// grown to score_subset).
namespace ransac_detail {
template <class Plugin, class = void>
struct HasScore : std::false_type {};
template <class Plugin>
struct HasScore<Plugin, std::void_t<decltype(std::declval<const Plugin&>().score(
                            std::declval<const typename Plugin::Model&>(), 0.0, 0.0, std::declval<Index&>()))>>
    : std::true_type {};
}  // namespace ransac_detail

template <class Plugin>
MsacOutcome msac(const Plugin& plugin, Span<const Index> candidates, const RansacParams& params,
                 typename Plugin::Model& best, std::vector<Index>& strided) {
  constexpr int s = Plugin::kSampleSize;
  MsacOutcome out;
  if (static_cast<Index>(candidates.size()) < s) {
    out.status = Status::too_few_points;
    return out;
  }
  // Large inputs: samples drawn from, and hypotheses scored on, an evenly strided subset (the
  // caller refines the winner on every candidate).
  if (params.score_subset >= 4 * s && candidates.size() > static_cast<std::size_t>(params.score_subset)) {
    const double step = double(candidates.size()) / double(params.score_subset);
    strided.clear();
    strided.reserve(static_cast<std::size_t>(params.score_subset));
    for (Index k = 0; k < params.score_subset; ++k)
      strided.push_back(candidates[static_cast<std::size_t>(double(k) * step)]);
    candidates = Span<const Index>(strided);
  }
  constexpr bool kScore = ransac_detail::HasScore<Plugin>::value;
  if constexpr (kScore) plugin.prepare(candidates);
  const auto n = static_cast<Index>(candidates.size());
  const double t2 = params.threshold * params.threshold;
  Rng rng(params.seed);
  double best_score = std::numeric_limits<double>::infinity();
  double needed = params.max_iterations;
  bool found = false;
  Index sample[s];
  typename Plugin::Model m;
  while (out.iterations < params.max_iterations && (out.iterations < needed || out.iterations < params.min_iterations)) {
    ++out.iterations;
    for (int k = 0; k < s; ++k) {  // s distinct candidates
      bool fresh;
      do {
        sample[k] = candidates[static_cast<std::size_t>(rng.next() % static_cast<std::uint64_t>(n))];
        fresh = true;
        for (int j = 0; j < k; ++j) fresh = fresh && sample[j] != sample[k];
      } while (!fresh);
    }
    if (!plugin.hypothesis(sample, m)) continue;
    double score = 0.0;
    Index inl = 0;
    if constexpr (kScore) {
      score = plugin.score(m, t2, best_score, inl);
    } else {
      for (const Index i : candidates) {
        const double r = plugin.residual(m, i);
        const double r2 = r * r;
        if (r2 < t2) {
          score += r2;
          ++inl;
        } else {
          score += t2;
        }
        if (score >= best_score) break;  // cannot win any more
      }
    }
    if (score >= best_score) continue;
    best_score = score;
    best = m;
    found = true;
    out.inliers = inl;
    const double w = double(inl) / double(n);
    const double p_fail = 1.0 - std::pow(w, s);
    if (p_fail <= 0.0) {
      needed = 0;
    } else if (p_fail < 1.0) {
      needed = std::log(1.0 - params.confidence) / std::log(p_fail);
    }
  }
  if (!found) out.status = Status::degenerate;
  return out;
}

template <class Plugin>
MsacOutcome msac(const Plugin& plugin, Span<const Index> candidates, const RansacParams& params,
                 typename Plugin::Model& best) {
  std::vector<Index> strided;
  return msac(plugin, candidates, params, best, strided);
}

}  // namespace surfgrasp
