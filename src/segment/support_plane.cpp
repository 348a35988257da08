// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: 2026 surfgrasp contributors
#include "surfgrasp/segment/support_plane.hpp"

#include <algorithm>
#include <limits>
#include <cmath>
#include <cstdint>
#include <cstring>

#include <Eigen/Geometry>

#include "surfgrasp/fit/ransac.hpp"

#include "../geometry/convex_hull.hpp"

namespace surfgrasp {
namespace {

// Planes through three points whose normal is within the tilt limit of `up`.
template <class Scalar>
struct HorizontalPlane {
  using Model = Plane;
  static constexpr int kSampleSize = 3;
  PointSpan<Scalar> pts;
  Eigen::Vector3d up;
  double cos_tilt;
  bool hypothesis(const Index* s, Plane& m) const {
    if (!fit_detail::plane_through(pts.col(s[0]).template cast<double>(), pts.col(s[1]).template cast<double>(),
                                   pts.col(s[2]).template cast<double>(), m))
      return false;
    if (m.normal.dot(up) < 0.0) {
      m.normal = -m.normal;
      m.d = -m.d;
    }
    return m.normal.dot(up) >= cos_tilt;
  }
  double residual(const Plane& m, Index i) const {
    return std::abs(m.normal.dot(pts.col(i).template cast<double>()) + m.d);
  }
};

// The least-squares sums of the points of `local` (relative to `shift`) within `threshold` of m.
// `local` holds the points as three planes of n4 doubles (x, then y, then z; n4 a multiple of 4,
// padded with NaN, which is never within the threshold). Branch-free (the inliers are scattered
// through the subset): a point that is out is masked to zeros. Point k's terms go to partial sums
// k % 4, added up as (S0 + S1) + (S2 + S3) at the end: four points at a time through AVX where the
// CPU has it, else two at a time (SSE2, NEON) into two pairs of sums; each lane computes the same
// expressions (no fused multiply-add: -ffp-contract=off, and AVX has none), so both give the same
// bits. |r| < t is tested as r < t and -r < t (no sign mask to keep in a register).
struct SumLanes {
  double sx[4], sy[4], sz[4], xx[4], xy[4], xz[4], yy[4], yz[4], zz[4];
  std::int64_t count[4];
};

fit_detail::PlaneSums lanes_total(const SumLanes& l, const Eigen::Vector3d& shift) {
  const auto total = [](const double* v) { return (v[0] + v[1]) + (v[2] + v[3]); };
  fit_detail::PlaneSums out;
  out.shift = shift;
  out.n = double((l.count[0] + l.count[1]) + (l.count[2] + l.count[3]));
  out.s[0] = total(l.sx), out.s[1] = total(l.sy), out.s[2] = total(l.sz);
  out.ss[0] = total(l.xx), out.ss[1] = total(l.xy), out.ss[2] = total(l.xz), out.ss[3] = total(l.yy);
  out.ss[4] = total(l.yz), out.ss[5] = total(l.zz);
  return out;
}

// Two lanes at a time: lanes 0-1 in the first pair of vectors, 2-3 in the second.
void sums_narrow(const double* xs, const double* ys, const double* zs, std::size_t n4, const double* plane,
                 double threshold, SumLanes& out) {
  typedef double V __attribute__((vector_size(16)));
  typedef std::int64_t M __attribute__((vector_size(16)));
  const V nx = {plane[0], plane[0]}, ny = {plane[1], plane[1]}, nz = {plane[2], plane[2]}, d = {plane[3], plane[3]};
  const V t = {threshold, threshold};
  V sx[2]{}, sy[2]{}, sz[2]{}, xx[2]{}, xy[2]{}, xz[2]{}, yy[2]{}, yz[2]{}, zz[2]{};
  M count[2]{};
  for (std::size_t k = 0; k < n4; k += 4)
    for (int h = 0; h < 2; ++h) {
      V x, y, z;
      std::memcpy(&x, xs + k + 2 * h, sizeof x);
      std::memcpy(&y, ys + k + 2 * h, sizeof y);
      std::memcpy(&z, zs + k + 2 * h, sizeof z);
      const V r = nx * x + ny * y + nz * z + d;
      const M in = (r < t) & (-r < t);
      const V wx = (V)((M)x & in), wy = (V)((M)y & in), wz = (V)((M)z & in);
      count[h] -= in;  // -1 per point in
      sx[h] += wx, sy[h] += wy, sz[h] += wz;
      xx[h] += wx * wx, xy[h] += wx * wy, xz[h] += wx * wz, yy[h] += wy * wy, yz[h] += wy * wz, zz[h] += wz * wz;
    }
  const auto store = [](const V* v, double* lane) {
    for (int h = 0; h < 2; ++h) lane[2 * h] = v[h][0], lane[2 * h + 1] = v[h][1];
  };
  store(sx, out.sx), store(sy, out.sy), store(sz, out.sz), store(xx, out.xx), store(xy, out.xy);
  store(xz, out.xz), store(yy, out.yy), store(yz, out.yz), store(zz, out.zz);
  for (int h = 0; h < 2; ++h) out.count[2 * h] = count[h][0], out.count[2 * h + 1] = count[h][1];
}

#if defined(__x86_64__) && (defined(__GNUC__) || defined(__clang__))
#define SURFGRASP_PLANE_AVX 1
// Four lanes at a time. (No lambdas: they would not inherit the AVX target.)
__attribute__((target("avx"))) void sums_wide(const double* xs, const double* ys, const double* zs, std::size_t n4,
                                              const double* plane, double threshold, SumLanes& out) {
  typedef double V __attribute__((vector_size(32)));
  typedef std::int64_t M __attribute__((vector_size(32)));
  const V nx = V{} + plane[0], ny = V{} + plane[1], nz = V{} + plane[2], d = V{} + plane[3], t = V{} + threshold;
  V sx{}, sy{}, sz{}, xx{}, xy{}, xz{}, yy{}, yz{}, zz{};
  M count{};
  for (std::size_t k = 0; k < n4; k += 4) {
    V x, y, z;
    std::memcpy(&x, xs + k, sizeof x);
    std::memcpy(&y, ys + k, sizeof y);
    std::memcpy(&z, zs + k, sizeof z);
    const V r = nx * x + ny * y + nz * z + d;
    const M in = (r < t) & (-r < t);
    const V wx = (V)((M)x & in), wy = (V)((M)y & in), wz = (V)((M)z & in);
    count -= in;
    sx += wx, sy += wy, sz += wz;
    xx += wx * wx, xy += wx * wy, xz += wx * wz, yy += wy * wy, yz += wy * wz, zz += wz * wz;
  }
  std::memcpy(out.sx, &sx, sizeof sx), std::memcpy(out.sy, &sy, sizeof sy), std::memcpy(out.sz, &sz, sizeof sz);
  std::memcpy(out.xx, &xx, sizeof xx), std::memcpy(out.xy, &xy, sizeof xy), std::memcpy(out.xz, &xz, sizeof xz);
  std::memcpy(out.yy, &yy, sizeof yy), std::memcpy(out.yz, &yz, sizeof yz), std::memcpy(out.zz, &zz, sizeof zz);
  std::memcpy(out.count, &count, sizeof count);
}
#else
#define SURFGRASP_PLANE_AVX 0
#endif

fit_detail::PlaneSums subset_sums(const std::vector<double>& local, std::size_t n4, const Eigen::Vector3d& shift,
                                  const Plane& m, double threshold) {
  const double d0 = m.d + m.normal.dot(shift);  // the plane in the subset's coordinates
  const double plane[4] = {m.normal.x(), m.normal.y(), m.normal.z(), d0};
  const double* xs = local.data();
  SumLanes lanes;
#if SURFGRASP_PLANE_AVX
  static const bool avx = __builtin_cpu_supports("avx");
  if (avx && detail::support_plane_wide_sums.load(std::memory_order_relaxed)) {
    sums_wide(xs, xs + n4, xs + 2 * n4, n4, plane, threshold, lanes);
    return lanes_total(lanes, shift);
  }
#endif
  sums_narrow(xs, xs + n4, xs + 2 * n4, n4, plane, threshold, lanes);
  return lanes_total(lanes, shift);
}

// subset_sums over points[indices] (relative to `shift`), gathered into `buf` a slice at a time.
// (Its residuals are taken relative to `shift`, the inlier split's after it absolutely: a point
// within rounding of the threshold can count in one and not the other.)
template <class Scalar>
fit_detail::PlaneSums all_sums(PointSpan<Scalar> points, const std::vector<Index>& indices, const Eigen::Vector3d& shift,
                               const Plane& m, double threshold, std::vector<double>& buf) {
  constexpr std::size_t kSlice = 4096;  // points, a multiple of 4
  fit_detail::PlaneSums out;
  out.shift = shift;
  for (std::size_t k0 = 0; k0 < indices.size(); k0 += kSlice) {
    const std::size_t n = std::min(kSlice, indices.size() - k0), n4 = (n + 3) / 4 * 4;
    buf.resize(3 * n4);
    for (std::size_t k = 0; k < n; ++k) {
      const Eigen::Vector3d q = points.col(indices[k0 + k]).template cast<double>() - shift;
      buf[k] = q.x(), buf[n4 + k] = q.y(), buf[2 * n4 + k] = q.z();
    }
    for (std::size_t k = n; k < n4; ++k)
      buf[k] = buf[n4 + k] = buf[2 * n4 + k] = std::numeric_limits<double>::quiet_NaN();
    const fit_detail::PlaneSums part = subset_sums(buf, n4, shift, m, threshold);
    out.n += part.n;
    for (int j = 0; j < 3; ++j) out.s[j] += part.s[j];
    for (int j = 0; j < 6; ++j) out.ss[j] += part.ss[j];
  }
  return out;
}

// A convex polygon (counter-clockwise) as its edges j -> i: the start (x, y) and the direction
// (dx, dy) = hull[i] - hull[j], one array each, with the cross products of the edge-by-edge test.
//
// Most points tested lie well inside (the objects on a table): horizontal slabs of the polygon
// accept them without the edges. For slab b, y in [y0, y1], let [l, r] be the x-range that the
// polygon holds at both y0 - d and y1 + d (d = 1e-6 m): the polygon is convex, so it holds the
// rectangle [l, r] x [y0 - d, y1 + d], and a point of [l + d, r - d] x [y0, y1] lies at least d
// inside every edge: its exact cross products are at least d |edge|, a million times the
// rounding of the computed ones, and the edge test says inside as well.
struct ConvexEdges {
  std::vector<double>& x;
  std::vector<double>& y;
  std::vector<double>& dx;
  std::vector<double>& dy;
  std::vector<double>& slab_lo;  // per slab, the accepted x-range (empty: lo > hi)
  std::vector<double>& slab_hi;
  double y_base = 0.0, inv_height = 0.0;

  // The polygon's x-range on the line at height yy ([+inf, -inf] when it misses it).
  void range_at(double yy, double& lo, double& hi) const {
    lo = std::numeric_limits<double>::infinity();
    hi = -lo;
    for (std::size_t k = 0; k < x.size(); ++k) {
      const double ya = y[k], yb = y[k] + dy[k];
      if (yy < std::min(ya, yb) || yy > std::max(ya, yb)) continue;
      if (dy[k] == 0.0) {
        lo = std::min({lo, x[k], x[k] + dx[k]});
        hi = std::max({hi, x[k], x[k] + dx[k]});
        continue;
      }
      const double xx = x[k] + dx[k] * ((yy - ya) / dy[k]);
      lo = std::min(lo, xx);
      hi = std::max(hi, xx);
    }
  }

  void set(const std::vector<Eigen::Vector2d>& hull) {
    const std::size_t n = hull.size() < 3 ? 0 : hull.size();
    x.resize(n), y.resize(n), dx.resize(n), dy.resize(n);
    for (std::size_t i = 0, j = n - 1; i < n; j = i++) {
      const Eigen::Vector2d e = hull[i] - hull[j];
      x[i] = hull[j].x(), y[i] = hull[j].y(), dx[i] = e.x(), dy[i] = e.y();
    }
    slab_lo.clear(), slab_hi.clear();
    if (n == 0) return;
    double y_min = hull[0].y(), y_max = hull[0].y();
    for (const Eigen::Vector2d& v : hull) y_min = std::min(y_min, v.y()), y_max = std::max(y_max, v.y());
    // 5 mm slabs (at most 4097 of them).
    constexpr double kDelta = 1e-6;
    const double height = std::max(0.005, (y_max - y_min) / 4096.0);
    const auto slabs = static_cast<std::size_t>((y_max - y_min) / height) + 1;
    y_base = y_min;
    inv_height = 1.0 / height;
    slab_lo.resize(slabs), slab_hi.resize(slabs);
    for (std::size_t b = 0; b < slabs; ++b) {
      // The slab is [y_base + b h, y_base + (b + 1) h]: the ranges on its lines moved out by kDelta.
      double l0, r0, l1, r1;
      range_at(y_base + double(b) * height - kDelta, l0, r0);
      range_at(y_base + double(b + 1) * height + kDelta, l1, r1);
      slab_lo[b] = std::max(l0, l1) + kDelta;
      slab_hi[b] = std::min(r0, r1) - kDelta;
    }
  }
  // Inside or on the boundary: no edge has the point on its right. False for fewer than 3.
  bool inside(double qx, double qy) const {
    const double t = (qy - y_base) * inv_height;
    if (t >= 0.0 && t < double(slab_lo.size())) {
      const auto b = static_cast<std::size_t>(t);
      if (qx >= slab_lo[b] && qx <= slab_hi[b]) return true;
    }
    return inside_edges(qx, qy);
  }
  bool inside_edges(double qx, double qy) const {
    if (x.empty()) return false;
    bool right = false;
    for (std::size_t k = 0; k < x.size(); ++k) right |= dx[k] * (qy - y[k]) - dy[k] * (qx - x[k]) < 0.0;
    return !right;
  }
};
}  // namespace

template <class Scalar>
void find_support_plane(PointSpan<Scalar> points, const SupportPlaneParams& p, SupportPlaneWorkspace& ws,
                        SupportPlane& out) {
  reset(out);
  if (!(p.up.norm() > 0.0) || !(p.max_tilt >= 0.0 && p.max_tilt < 1.5708) || p.max_planes < 1 || p.min_inliers < 3 ||
      !(p.min_height >= 0.0 && p.max_height > p.min_height) || p.ransac_subset < 3 || !(p.ransac.threshold > 0.0) ||
      !(p.extent_cell > 0.0)) {
    out.status = Status::invalid_argument;
    return;
  }
  const Eigen::Vector3d up = p.up.normalized();
  std::vector<Index>& remaining = ws.remaining;
  remaining.clear();
  remaining.reserve(static_cast<std::size_t>(points.cols()));
  for (Index i = 0; i < static_cast<Index>(points.cols()); ++i)
    if (is_finite_point(points.col(i))) remaining.push_back(i);
  if (static_cast<Index>(remaining.size()) < p.min_inliers) {
    out.status = Status::too_few_points;
    return;
  }
  // The horizontal planes found: ws.planes[k], ws.plane_inliers[k], ws.plane_rms[k] for k < found.
  // The inlier lists are never destroyed, so that their capacity serves the next frame.
  std::size_t found = 0;
  ws.planes.clear();
  ws.plane_rms.clear();
  const HorizontalPlane<Scalar> plugin{points, up, std::cos(p.max_tilt)};
  for (int k = 0; k < p.max_planes && static_cast<Index>(remaining.size()) >= p.min_inliers; ++k) {
    // Hypotheses scored on an evenly strided subset; inliers and refinement on every point.
    std::vector<Index>& subset = ws.subset;
    subset.clear();
    const std::size_t stride = std::max<std::size_t>(1, remaining.size() / static_cast<std::size_t>(p.ransac_subset));
    subset.reserve(remaining.size() / stride + 1);
    for (std::size_t i = 0; i < remaining.size(); i += stride) subset.push_back(remaining[i]);
    RansacParams rp = p.ransac;
    rp.seed = p.ransac.seed + static_cast<std::uint64_t>(k);
    // Only a plane with min_relative_size of the largest horizontal one found so far can still
    // matter: stop when too few points remain for one, and draw only the hypotheses that find one
    // that big with the RANSAC confidence.
    std::size_t biggest = 0;
    for (std::size_t g = 0; g < found; ++g) biggest = std::max(biggest, ws.plane_inliers[g].size());
    if (biggest > 0) {
      const double need = p.min_relative_size * double(biggest);
      if (double(remaining.size()) < need) break;
      const double w = need / double(remaining.size());
      const double p_miss = 1.0 - w * w * w;
      if (p_miss > 0.0 && p_miss < 1.0)
        rp.max_iterations = std::clamp(static_cast<int>(std::ceil(std::log(1.0 - rp.confidence) / std::log(p_miss))),
                                       std::max(rp.min_iterations, 1), rp.max_iterations);
    }
    Plane m;
    if (msac(plugin, Span<const Index>(subset), rp, m, ws.strided).status != Status::ok) break;
    // Least squares over a band truncated at the threshold is pulled towards the hypothesis that
    // cut it: iterate until the inliers settle (at least refine_rounds, at most 4 times as many),
    // on the subset, gathered once into contiguous doubles about its first point; then once on
    // every point.
    std::vector<double>& local = ws.local;
    const Eigen::Vector3d shift = points.col(subset.front()).template cast<double>();
    const std::size_t n4 = (subset.size() + 3) / 4 * 4;
    local.assign(3 * n4, std::numeric_limits<double>::quiet_NaN());
    for (std::size_t k = 0; k < subset.size(); ++k) {
      const Eigen::Vector3d q = points.col(subset[k]).template cast<double>() - shift;
      local[k] = q.x(), local[n4 + k] = q.y(), local[2 * n4 + k] = q.z();
    }
    Eigen::Vector3d centroid;
    Eigen::Matrix3d basis;
    const int max_rounds = 4 * std::max(rp.refine_rounds, 1);
    double before = 0.0;
    for (int round = 0; round < max_rounds; ++round) {
      const fit_detail::PlaneSums sums = subset_sums(local, n4, shift, m, rp.threshold);
      const bool settled = round >= rp.refine_rounds && sums.n == before;
      before = sums.n;
      if (settled || !fit_detail::plane_from_sums(sums, m, centroid, basis)) break;
    }
    // Once more on every remaining point (in slices gathered as the subset was).
    (void)fit_detail::plane_from_sums(all_sums(points, remaining, shift, m, rp.threshold, local), m, centroid, basis);
    // The plane's inliers, and the rest (in one pass: both lists stay sorted).
    if (ws.plane_inliers.size() == found) ws.plane_inliers.emplace_back();
    std::vector<Index>& inliers = ws.plane_inliers[found];
    std::vector<Index>& rest = ws.rest;
    inliers.clear();
    inliers.reserve(remaining.size());
    rest.clear();
    rest.reserve(static_cast<std::size_t>(points.cols()));  // as remaining: they swap
    double ss = 0.0;
    for (const Index i : remaining) {
      const double r = plugin.residual(m, i);
      if (r < rp.threshold) {
        inliers.push_back(i);
        ss += r * r;
      } else {
        rest.push_back(i);
      }
    }
    if (static_cast<Index>(inliers.size()) < p.min_inliers) break;
    remaining.swap(rest);
    if (m.normal.dot(up) >= std::cos(p.max_tilt)) {
      ws.planes.push_back(m);
      ws.plane_rms.push_back(std::sqrt(ss / double(inliers.size())));
      ++found;
    }
  }
  out.planes_found = static_cast<int>(found);
  if (found == 0) {
    out.status = Status::degenerate;
    return;
  }
  const auto inliers_of = [&ws](std::size_t k) { return ws.plane_inliers[k].size(); };
  std::size_t largest = 0;
  for (std::size_t k = 1; k < found; ++k)
    if (inliers_of(k) > inliers_of(largest)) largest = k;
  // The highest plane along `up` (n . p = -d) among the big enough ones.
  std::size_t best = largest;
  for (std::size_t k = 0; k < found; ++k)
    if (double(inliers_of(k)) >= p.min_relative_size * double(inliers_of(largest)) && -ws.planes[k].d > -ws.planes[best].d)
      best = k;
  out.plane = ws.planes[best];
  out.inliers.assign(ws.plane_inliers[best].begin(), ws.plane_inliers[best].end());
  out.rms = ws.plane_rms[best];

  // The largest 8-connected patch of inlier cells in the plane is the support's extent.
  const Eigen::Vector3d n = out.plane.normal;
  const Eigen::Vector3d e1 = n.unitOrthogonal(), e2 = n.cross(e1);
  // A cell (cu, cv) packs into one 64-bit key, unsigned so that negative coordinates are fine.
  const auto pack = [](std::int32_t cu, std::int32_t cv) {
    return (std::uint64_t(std::uint32_t(cu)) << 32) | std::uint64_t(std::uint32_t(cv));
  };
  // floor(x / cell) clamped to +-1e9, inline: without -msse4.1, std::floor is a library call.
  const auto cell = [&p](double u) {
    const double x = std::clamp(u / p.extent_cell, -1e9, 1e9);
    const auto t = static_cast<std::int32_t>(x);              // toward zero
    return double(t) > x ? t - 1 : t;
  };
  // The inliers in the plane's coordinates (e1, e2), once: the cells, the patch and its rows use them.
  std::vector<Eigen::Vector2d>& uv = ws.uv;
  uv.resize(out.inliers.size());
  std::vector<std::uint64_t>& keys = ws.keys;
  keys.resize(out.inliers.size());
  std::int32_t u_lo = std::numeric_limits<std::int32_t>::max(), u_hi = std::numeric_limits<std::int32_t>::min();
  std::int32_t v_lo = u_lo, v_hi = u_hi;
  for (std::size_t k = 0; k < out.inliers.size(); ++k) {
    const Eigen::Vector3d q = points.col(out.inliers[k]).template cast<double>();
    uv[k] = Eigen::Vector2d(q.dot(e1), q.dot(e2));
    const std::int32_t cu = cell(uv[k].x()), cv = cell(uv[k].y());
    keys[k] = pack(cu, cv);
    u_lo = std::min(u_lo, cu), u_hi = std::max(u_hi, cu);
    v_lo = std::min(v_lo, cv), v_hi = std::max(v_hi, cv);
  }
  // The 8-connected components of the occupied cells. component[c] is -1 for an occupied cell
  // not yet labelled, -2 for no cell, then the label.
  std::vector<std::int32_t>& component = ws.component;
  std::vector<std::ptrdiff_t>& stack = ws.stack;
  const auto flood_fill = [&component, &stack](auto&& neighbours) {
    std::int32_t labels = 0;
    for (std::size_t c0 = 0; c0 < component.size(); ++c0) {
      if (component[c0] != -1) continue;
      component[c0] = labels;
      stack.assign(1, static_cast<std::ptrdiff_t>(c0));
      while (!stack.empty()) {
        const std::ptrdiff_t c = stack.back();
        stack.pop_back();
        neighbours(c, [&](std::ptrdiff_t j) {
          if (component[static_cast<std::size_t>(j)] != -1) return;
          component[static_cast<std::size_t>(j)] = labels;
          stack.push_back(j);
        });
      }
      ++labels;
    }
    return labels;
  };
  std::vector<std::int32_t>& of_inlier = ws.of_inlier;
  of_inlier.resize(out.inliers.size());
  std::int32_t components = 0;
  const std::uint64_t gw = std::uint64_t(std::int64_t(u_hi) - u_lo + 1), gh = std::uint64_t(std::int64_t(v_hi) - v_lo + 1);
  if (gw * gh <= std::max<std::uint64_t>(1 << 16, 8 * std::uint64_t(out.inliers.size()))) {
    // A dense grid over the cells' bounding box (the usual case: a table is a few hundred cells
    // across).
    const auto linear = [&](std::uint64_t key) {
      const auto cu = static_cast<std::int32_t>(std::uint32_t(key >> 32));
      const auto cv = static_cast<std::int32_t>(std::uint32_t(key & 0xffffffffULL));
      return std::uint64_t(cu - u_lo) * gh + std::uint64_t(cv - v_lo);
    };
    component.assign(gw * gh, -2);
    for (const std::uint64_t key : keys) component[linear(key)] = -1;
    const auto h = static_cast<std::ptrdiff_t>(gh), w = static_cast<std::ptrdiff_t>(gw);
    components = flood_fill([h, w](std::ptrdiff_t c, auto&& visit) {
      const std::ptrdiff_t cu = c / h, cv = c % h;
      for (std::ptrdiff_t u = std::max<std::ptrdiff_t>(cu - 1, 0); u <= std::min(cu + 1, w - 1); ++u)
        for (std::ptrdiff_t v = std::max<std::ptrdiff_t>(cv - 1, 0); v <= std::min(cv + 1, h - 1); ++v)
          visit(u * h + v);
    });
    for (std::size_t k = 0; k < keys.size(); ++k) of_inlier[k] = component[linear(keys[k])];
  } else {
    // A sparse one: the cells as a sorted array (a hash map would allocate a node per cell every
    // frame).
    std::vector<std::uint64_t>& cells = ws.cells;
    cells.assign(keys.begin(), keys.end());
    std::sort(cells.begin(), cells.end());
    cells.erase(std::unique(cells.begin(), cells.end()), cells.end());
    const auto cell_index = [&cells](std::uint64_t key) -> std::ptrdiff_t {
      const auto it = std::lower_bound(cells.begin(), cells.end(), key);
      return it != cells.end() && *it == key ? it - cells.begin() : -1;
    };
    component.assign(cells.size(), -1);
    components = flood_fill([&](std::ptrdiff_t c, auto&& visit) {
      const std::uint64_t key = cells[static_cast<std::size_t>(c)];
      const auto cu = static_cast<std::int32_t>(std::uint32_t(key >> 32));
      const auto cv = static_cast<std::int32_t>(std::uint32_t(key & 0xffffffffULL));
      for (int du = -1; du <= 1; ++du)
        for (int dv = -1; dv <= 1; ++dv) {
          const std::ptrdiff_t j = cell_index(pack(cu + du, cv + dv));
          if (j >= 0) visit(j);
        }
    });
    for (std::size_t k = 0; k < keys.size(); ++k)
      of_inlier[k] = component[static_cast<std::size_t>(cell_index(keys[k]))];
  }
  std::vector<Index>& count = ws.count;
  count.assign(static_cast<std::size_t>(components), 0);
  for (const std::int32_t c : of_inlier) ++count[static_cast<std::size_t>(c)];
  const auto main_patch = static_cast<std::int32_t>(std::max_element(count.begin(), count.end()) - count.begin());
  // The hull of the patch from the extreme points of each row along e2 (1 mm rows, coarser only
  // for a patch over 8 m long: within a row's height of the hull of all its points, at a fraction
  // of the cost).
  std::vector<Index>& patch = ws.patch;
  patch.clear();
  patch.reserve(static_cast<std::size_t>(count[static_cast<std::size_t>(main_patch)]));
  double lo = std::numeric_limits<double>::infinity(), hi = -lo;
  std::size_t kept = 0;  // the patch's coordinates move to the front of uv
  for (std::size_t k = 0; k < out.inliers.size(); ++k) {
    if (of_inlier[k] != main_patch) continue;
    patch.push_back(out.inliers[k]);
    uv[kept++] = uv[k];
    const double y = uv[k].y();
    lo = std::min(lo, y);
    hi = std::max(hi, y);
  }
  constexpr std::size_t kMaxRows = 8192;
  const double row_height = std::max(0.001, (hi - lo) / double(kMaxRows - 2));
  lo = std::floor(lo / row_height) * row_height;  // rows on a fixed grid: 1 mm rows as they always were
  const std::size_t n_rows = std::min(kMaxRows, static_cast<std::size_t>((hi - lo) / row_height) + 1);
  const double inf = std::numeric_limits<double>::infinity();
  std::vector<std::pair<Eigen::Vector2d, Eigen::Vector2d>>& rows = ws.rows;
  rows.assign(n_rows, {Eigen::Vector2d(inf, 0.0), Eigen::Vector2d(-inf, 0.0)});  // leftmost, rightmost
  for (std::size_t k = 0; k < kept; ++k) {
    const Eigen::Vector2d& f2 = uv[k];
    const std::size_t r = std::min(n_rows - 1, static_cast<std::size_t>((f2.y() - lo) / row_height));
    if (f2.x() < rows[r].first.x()) rows[r].first = f2;
    if (f2.x() > rows[r].second.x()) rows[r].second = f2;
  }
  out.inliers.assign(patch.begin(), patch.end());  // a copy: each list keeps its capacity
  std::vector<Eigen::Vector2d>& flat = ws.flat;
  flat.clear();
  flat.reserve(2 * rows.size());
  for (const auto& r : rows) {
    if (!(r.first.x() <= r.second.x())) continue;  // an empty row
    flat.push_back(r.first);
    flat.push_back(r.second);
  }
  geometry_internal::convex_hull(flat, ws.hull);
  ConvexEdges hull{ws.edge_x, ws.edge_y, ws.edge_dx, ws.edge_dy, ws.slab_lo, ws.slab_hi};
  hull.set(ws.hull);
  for (Index i = 0; i < static_cast<Index>(points.cols()); ++i) {
    if (!is_finite_point(points.col(i))) continue;
    const Eigen::Vector3d q = points.col(i).template cast<double>();
    const double h = n.dot(q) + out.plane.d;
    if (h > p.min_height && h < p.max_height && hull.inside(q.dot(e1), q.dot(e2)))
      out.above.push_back(i);
  }
}

template <class Scalar>
SupportPlane find_support_plane(PointSpan<Scalar> points, const SupportPlaneParams& params) {
  SupportPlaneWorkspace ws;
  SupportPlane out;
  find_support_plane(points, params, ws, out);
  return out;
}

#define SURFGRASP_INSTANTIATE_SUPPORT(S)                                                        \
  template SupportPlane find_support_plane<S>(PointSpan<S>, const SupportPlaneParams&);      \
  template void find_support_plane<S>(PointSpan<S>, const SupportPlaneParams&, SupportPlaneWorkspace&, SupportPlane&);
SURFGRASP_INSTANTIATE_SUPPORT(float)
#if SURFGRASP_WITH_DOUBLE
SURFGRASP_INSTANTIATE_SUPPORT(double)
#endif
#undef SURFGRASP_INSTANTIATE_SUPPORT

}  // namespace surfgrasp
