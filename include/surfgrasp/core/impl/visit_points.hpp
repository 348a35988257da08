// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: 2026 surfgrasp contributors
#pragma once

// The frame every per-point driver shares (normals, RSD, principal curvatures): check the
// neighbour source and the execution, mark every point invalid when the source visits only some,
// then visit the source's points on the requested threads, each thread with a cursor (the first
// thread with the caller's, using the source's scratch list; the others with their own) and its
// own state, and count the points whose status is ok.

#include <array>
#include <optional>

#include "surfgrasp/core/neighbor_index.hpp"
#include "surfgrasp/core/parallel.hpp"

namespace surfgrasp::detail {

// args_ok: the driver's own checks (sizes, parameters). mark_invalid(): the initial fill, called
// when the cursor skips points (the non-finite ones). make_visit(cursor), once per thread, returns
// the thread's visit(i) -> PointStatus, which computes and stores point i's values.
template <class Source, class MarkInvalid, class MakeVisit>
BatchResult visit_points(const Source& source, Index n, bool args_ok, const Execution& exec,
                         MarkInvalid&& mark_invalid, MakeVisit&& make_visit) {
  BatchResult res;
  NeighborCursor<Source> cursor(source);
  if (!args_ok || !cursor.valid_for(n)) {
    res.status = Status::invalid_argument;
    return res;
  }
  const Index visits = cursor.order_size(n);
  const int threads = thread_count(exec, visits);
  if (threads == 0) {
    res.status = Status::invalid_argument;
    return res;
  }
  if (visits < n) mark_invalid();
  std::array<Index, Execution::kMaxThreads> valid{};
  res.threads = parallel_runs(threads, visits, [&](int t, Index begin, Index end) {
    std::optional<NeighborCursor<Source>> own;  // another thread's: its own list
    NeighborCursor<Source>& cur = t == 0 ? cursor : own.emplace(source, false);
    auto visit = make_visit(cur);
    Index ok = 0;
    for (Index k = begin; k < end; ++k) ok += visit(cur.order_at(k)) == PointStatus::ok ? 1 : 0;
    valid[static_cast<std::size_t>(t)] = ok;
  });
  for (int t = 0; t < threads; ++t) res.valid += valid[static_cast<std::size_t>(t)];
  return res;
}

}  // namespace surfgrasp::detail
