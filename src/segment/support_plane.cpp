// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: 2026 surfgrasp contributors
//
// find_support_plane in five stages (the driver at the end):
//   1. extract_plane, again and again: a RANSAC hypothesis on a subset, least squares refined on
//      it until the inliers settle, once more on every point, the inliers split off;
//   2. choose_support: the highest big-enough horizontal plane;
//   3. keep_largest_patch: its inliers cut to their largest 8-connected patch of cells;
//   4. patch_hull: the convex hull of that patch, in the plane;
//   5. points_above: the points over the hull within the height band.
// The passes over the points are kernels (src/simd/plane_kernels.hpp).
#include "surfgrasp/segment/support_plane.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>

#include <Eigen/Geometry>

#include "surfgrasp/fit/ransac.hpp"

#include "../geometry/convex_hull.hpp"
#include "../simd/plane_kernels.hpp"

namespace surfgrasp {
namespace {

// A plane as the kernels take it: {nx, ny, nz, d}.
struct PlaneRow {
  double v[4];
  PlaneRow(const Eigen::Vector3d& n, double d) : v{n.x(), n.y(), n.z(), d} {}
  explicit PlaneRow(const Plane& m) : PlaneRow(m.normal, m.d) {}
};

// Planes through three points whose normal is within the tilt limit of `up`.
template <class Scalar>
struct HorizontalPlane {
  using Model = Plane;
  static constexpr int kSampleSize = 3;
  PointSpan<Scalar> pts;
  Eigen::Vector3d up;
  double cos_tilt;
  bool hypothesis(const Index* s, Plane& m) const {
    if (!plane_through(pts.col(s[0]).template cast<double>(), pts.col(s[1]).template cast<double>(),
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

// The least-squares sums of the points (xs, ys, zs)[k < n4] relative to `shift` (n4 a multiple
// of 4, NaN padding) within `threshold` of m.
PlaneSums shifted_sums(const double* xs, std::size_t stride, std::size_t n4, const Eigen::Vector3d& shift,
                                   const Plane& m, double threshold) {
  const PlaneRow local(m.normal, m.d + m.normal.dot(shift));  // the plane in the shifted coordinates
  simd::PlaneLanes l;
  simd::plane_sums(xs, xs + stride, xs + 2 * stride, n4, local.v, threshold, l);
  const auto total = [](const double* v) { return (v[0] + v[1]) + (v[2] + v[3]); };
  PlaneSums out;
  out.shift = shift;
  out.n = double((l.count[0] + l.count[1]) + (l.count[2] + l.count[3]));
  out.s[0] = total(l.sx), out.s[1] = total(l.sy), out.s[2] = total(l.sz);
  out.ss[0] = total(l.xx), out.ss[1] = total(l.xy), out.ss[2] = total(l.xz), out.ss[3] = total(l.yy);
  out.ss[4] = total(l.yz), out.ss[5] = total(l.zz);
  return out;
}

// points[idx[k]] - shift, k < n, into three planes of n4 doubles (NaN from n to n4).
template <class Scalar>
void gather(PointSpan<Scalar> points, const Index* idx, std::size_t n, std::size_t n4, const Eigen::Vector3d& shift,
            double* out) {
  const double s[3] = {shift.x(), shift.y(), shift.z()};
  simd::gather_shifted(points.data(), points.outerStride(), idx, n, s, out, out + n4, out + 2 * n4);
  for (std::size_t k = n; k < n4; ++k) out[k] = out[n4 + k] = out[2 * n4 + k] = std::numeric_limits<double>::quiet_NaN();
}

// shifted_sums over points[indices], gathered into `buf` a slice at a time.
template <class Scalar>
PlaneSums all_sums(PointSpan<Scalar> points, const std::vector<Index>& indices, const Eigen::Vector3d& shift,
                               const Plane& m, double threshold, std::vector<double>& buf) {
  constexpr std::size_t kSlice = 4096;  // points, a multiple of 4
  PlaneSums out;
  out.shift = shift;
  for (std::size_t k0 = 0; k0 < indices.size(); k0 += kSlice) {
    const std::size_t n = std::min(kSlice, indices.size() - k0), n4 = (n + 3) / 4 * 4;
    buf.resize(3 * n4);
    gather(points, indices.data() + k0, n, n4, shift, buf.data());
    const PlaneSums part = shifted_sums(buf.data(), n4, n4, shift, m, threshold);
    out.n += part.n;
    for (int j = 0; j < 3; ++j) out.s[j] += part.s[j];
    for (int j = 0; j < 6; ++j) out.ss[j] += part.ss[j];
  }
  return out;
}

// The valid points' indices (finite, not the no-return origin), ascending.
template <class Scalar>
void valid_indices(PointSpan<Scalar> points, std::vector<Index>& out) {
  out.clear();
  out.reserve(static_cast<std::size_t>(points.cols()));
  for (Index i = 0; i < static_cast<Index>(points.cols()); ++i)
    if (is_valid_point(points.col(i))) out.push_back(i);
}

bool valid_params(const SupportPlaneParams& p) {
  return p.up.norm() > 0.0 && p.max_tilt >= 0.0 && p.max_tilt < 1.5708 && p.max_planes >= 1 && p.min_inliers >= 3 &&
         p.min_height >= 0.0 && p.max_height > p.min_height && p.ransac_subset >= 3 && p.ransac.threshold > 0.0 &&
         p.extent_cell > 0.0;
}

// --- 1. one plane after another ---------------------------------------------------------------

// A RANSAC hypothesis for the next plane, scored on an evenly strided subset of `remaining` (left
// in ws.subset). Once a plane was found, only one with min_relative_size of the largest so far can
// still matter: none when too few points remain for one, and only the draws that find one that big
// with the RANSAC confidence.
template <class Scalar>
bool hypothesis(const HorizontalPlane<Scalar>& plugin, const SupportPlaneParams& p, std::size_t biggest, int k,
                SupportPlaneWorkspace& ws, Plane& m) {
  const std::vector<Index>& remaining = ws.remaining;
  std::vector<Index>& subset = ws.subset;
  subset.clear();
  const std::size_t stride = std::max<std::size_t>(1, remaining.size() / static_cast<std::size_t>(p.ransac_subset));
  subset.reserve(remaining.size() / stride + 1);
  for (std::size_t i = 0; i < remaining.size(); i += stride) subset.push_back(remaining[i]);
  RansacParams rp = p.ransac;
  rp.seed = p.ransac.seed + static_cast<std::uint64_t>(k);
  if (biggest > 0) {
    const double need = p.min_relative_size * double(biggest);
    if (double(remaining.size()) < need) return false;
    const double w = need / double(remaining.size());
    const double p_miss = 1.0 - w * w * w;
    if (p_miss > 0.0 && p_miss < 1.0)
      rp.max_iterations = std::clamp(static_cast<int>(std::ceil(std::log(1.0 - rp.confidence) / std::log(p_miss))),
                                     std::max(rp.min_iterations, 1), rp.max_iterations);
  }
  return msac(plugin, Span<const Index>(subset), rp, m, ws.strided).status == Status::ok;
}

// Least squares over a band truncated at the threshold is pulled towards the hypothesis that cut
// it: refine on the subset until its inliers settle (at least refine_rounds, at most 4 times as
// many), then once on every remaining point. The sums are taken about a subset point on the
// hypothesis' plane: about any point of the frame, a far outlier (a pixel at 1e6 m) would make
// them cancel catastrophically.
template <class Scalar>
void refine(const HorizontalPlane<Scalar>& plugin, const RansacParams& rp, SupportPlaneWorkspace& ws, Plane& m) {
  const std::vector<Index>& subset = ws.subset;
  Index anchor = subset.front();
  for (const Index i : subset)
    if (plugin.residual(m, i) < rp.threshold) {
      anchor = i;
      break;
    }
  const Eigen::Vector3d shift = plugin.pts.col(anchor).template cast<double>();
  const std::size_t n4 = (subset.size() + 3) / 4 * 4;
  std::vector<double>& local = ws.local;
  local.resize(3 * n4);
  gather(plugin.pts, subset.data(), subset.size(), n4, shift, local.data());
  const int max_rounds = 4 * std::max(rp.refine_rounds, 1);
  double before = 0.0;
  for (int round = 0; round < max_rounds; ++round) {
    const PlaneSums sums = shifted_sums(local.data(), n4, n4, shift, m, rp.threshold);
    const bool settled = round >= rp.refine_rounds && sums.n == before;
    before = sums.n;
    if (settled || !least_squares_plane(sums, m)) break;
  }
  (void)least_squares_plane(all_sums(plugin.pts, ws.remaining, shift, m, rp.threshold, local), m);
}

// The points of ws.remaining within the threshold of m into `inliers`, the others into ws.rest
// (both stay sorted); returns their sum of squared residuals.
template <class Scalar>
double split_inliers(PointSpan<Scalar> points, const Plane& m, double threshold, SupportPlaneWorkspace& ws,
                     std::vector<Index>& inliers) {
  const std::vector<Index>& remaining = ws.remaining;
  std::vector<Index>& rest = ws.rest;
  inliers.clear();
  inliers.reserve(remaining.size());
  rest.clear();
  rest.reserve(static_cast<std::size_t>(points.cols()));  // as remaining: they swap
  const PlaneRow plane(m);
  double ss = 0.0;
  double r[256];  // the residuals, a slice at a time
  for (std::size_t k0 = 0; k0 < remaining.size(); k0 += 256) {
    const std::size_t n = std::min<std::size_t>(256, remaining.size() - k0);
    simd::plane_residuals(points.data(), points.outerStride(), remaining.data() + k0, n, plane.v, r);
    for (std::size_t k = 0; k < n; ++k) {
      const Index i = remaining[k0 + k];
      if (r[k] < threshold) {
        inliers.push_back(i);
        ss += r[k] * r[k];
      } else {
        rest.push_back(i);
      }
    }
  }
  return ss;
}

// The horizontal planes, one after the other, into ws.planes, ws.plane_inliers and ws.plane_rms
// (the inlier lists are never destroyed, so that their capacity serves the next frame); returns
// how many.
template <class Scalar>
std::size_t extract_planes(PointSpan<Scalar> points, const SupportPlaneParams& p, const Eigen::Vector3d& up,
                           SupportPlaneWorkspace& ws) {
  std::size_t found = 0;
  ws.planes.clear();
  ws.plane_rms.clear();
  const HorizontalPlane<Scalar> plugin{points, up, std::cos(p.max_tilt)};
  for (int k = 0; k < p.max_planes && static_cast<Index>(ws.remaining.size()) >= p.min_inliers; ++k) {
    std::size_t biggest = 0;
    for (std::size_t g = 0; g < found; ++g) biggest = std::max(biggest, ws.plane_inliers[g].size());
    Plane m;
    if (!hypothesis(plugin, p, biggest, k, ws, m)) break;
    refine(plugin, p.ransac, ws, m);
    if (ws.plane_inliers.size() == found) ws.plane_inliers.emplace_back();
    std::vector<Index>& inliers = ws.plane_inliers[found];
    const double ss = split_inliers(points, m, p.ransac.threshold, ws, inliers);
    if (static_cast<Index>(inliers.size()) < p.min_inliers) break;
    ws.remaining.swap(ws.rest);
    if (m.normal.dot(up) >= std::cos(p.max_tilt)) {  // (refined: it may have tilted out)
      ws.planes.push_back(m);
      ws.plane_rms.push_back(std::sqrt(ss / double(inliers.size())));
      ++found;
    }
  }
  return found;
}

// --- 2. the support among them -----------------------------------------------------------------

// The highest plane along `up` (n . p = -d) among those with min_relative_size of the largest's
// inliers.
std::size_t choose_support(const SupportPlaneWorkspace& ws, std::size_t found, double min_relative_size) {
  const auto inliers_of = [&ws](std::size_t k) { return ws.plane_inliers[k].size(); };
  std::size_t largest = 0;
  for (std::size_t k = 1; k < found; ++k)
    if (inliers_of(k) > inliers_of(largest)) largest = k;
  std::size_t best = largest;
  for (std::size_t k = 0; k < found; ++k)
    if (double(inliers_of(k)) >= min_relative_size * double(inliers_of(largest)) && -ws.planes[k].d > -ws.planes[best].d)
      best = k;
  return best;
}

// --- 3. its largest patch ---------------------------------------------------------------------

// Labels the -1 entries of `component` by connected component (`neighbours(c, visit)` calls visit
// on each neighbour of c); returns the number of components.
template <class Neighbours>
std::int32_t flood_fill(std::vector<std::int32_t>& component, std::vector<std::ptrdiff_t>& stack,
                        Neighbours&& neighbours) {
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
}

inline std::int32_t cell_u(std::uint64_t key) { return static_cast<std::int32_t>(std::uint32_t(key >> 32)); }
inline std::int32_t cell_v(std::uint64_t key) { return static_cast<std::int32_t>(std::uint32_t(key & 0xffffffffULL)); }

// The component of each key's cell (8-connected), into ws.of_inlier; returns the number of
// components. `range` is the cells' {u_lo, u_hi, v_lo, v_hi}.
std::int32_t cell_components(const std::int32_t range[4], SupportPlaneWorkspace& ws) {
  const std::vector<std::uint64_t>& keys = ws.keys;
  std::vector<std::int32_t>& component = ws.component;
  std::vector<std::int32_t>& of_inlier = ws.of_inlier;
  of_inlier.resize(keys.size());
  const std::int32_t u_lo = range[0], v_lo = range[2];
  const std::uint64_t gw = std::uint64_t(std::int64_t(range[1]) - u_lo + 1);
  const std::uint64_t gh = std::uint64_t(std::int64_t(range[3]) - v_lo + 1);
  if (gw * gh <= std::max<std::uint64_t>(1 << 16, 8 * std::uint64_t(keys.size()))) {
    // A dense grid over the cells' bounding box (the usual case: a table is a few hundred cells
    // across).
    const auto linear = [&](std::uint64_t key) {
      return std::uint64_t(cell_u(key) - u_lo) * gh + std::uint64_t(cell_v(key) - v_lo);
    };
    component.assign(gw * gh, -2);  // -2: no cell
    for (const std::uint64_t key : keys) component[linear(key)] = -1;
    const auto h = static_cast<std::ptrdiff_t>(gh), w = static_cast<std::ptrdiff_t>(gw);
    const std::int32_t components = flood_fill(component, ws.stack, [h, w](std::ptrdiff_t c, auto&& visit) {
      const std::ptrdiff_t cu = c / h, cv = c % h;
      for (std::ptrdiff_t u = std::max<std::ptrdiff_t>(cu - 1, 0); u <= std::min(cu + 1, w - 1); ++u)
        for (std::ptrdiff_t v = std::max<std::ptrdiff_t>(cv - 1, 0); v <= std::min(cv + 1, h - 1); ++v) visit(u * h + v);
    });
    for (std::size_t k = 0; k < keys.size(); ++k) of_inlier[k] = component[linear(keys[k])];
    return components;
  }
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
  const std::int32_t components = flood_fill(component, ws.stack, [&](std::ptrdiff_t c, auto&& visit) {
    const std::uint64_t key = cells[static_cast<std::size_t>(c)];
    for (int du = -1; du <= 1; ++du)
      for (int dv = -1; dv <= 1; ++dv) {
        const std::ptrdiff_t j = cell_index(simd::scalar::pack_cell(cell_u(key) + du, cell_v(key) + dv));
        if (j >= 0) visit(j);
      }
  });
  for (std::size_t k = 0; k < keys.size(); ++k) of_inlier[k] = component[static_cast<std::size_t>(cell_index(keys[k]))];
  return components;
}

// Cuts out.inliers to their largest 8-connected patch of extent_cell cells in the plane (e1, e2);
// the patch's in-plane coordinates are left at the front of ws.uv (2 doubles each). Returns how
// many.
template <class Scalar>
std::size_t keep_largest_patch(PointSpan<Scalar> points, double cell, const Eigen::Vector3d& e1,
                               const Eigen::Vector3d& e2, SupportPlaneWorkspace& ws, SupportPlane& out) {
  const std::size_t n = out.inliers.size();
  ws.uv.resize(2 * n);
  ws.keys.resize(n);
  std::int32_t range[4] = {std::numeric_limits<std::int32_t>::max(), std::numeric_limits<std::int32_t>::min(),
                           std::numeric_limits<std::int32_t>::max(), std::numeric_limits<std::int32_t>::min()};
  const double a[3] = {e1.x(), e1.y(), e1.z()}, b[3] = {e2.x(), e2.y(), e2.z()};
  simd::plane_coords(points.data(), points.outerStride(), out.inliers.data(), n, a, b, cell, ws.uv.data(),
                     ws.keys.data(), range);
  const std::int32_t components = cell_components(range, ws);
  std::vector<Index>& count = ws.count;
  count.assign(static_cast<std::size_t>(components), 0);
  for (const std::int32_t c : ws.of_inlier) ++count[static_cast<std::size_t>(c)];
  const auto main_patch = static_cast<std::int32_t>(std::max_element(count.begin(), count.end()) - count.begin());
  std::vector<Index>& patch = ws.patch;
  patch.clear();
  std::size_t kept = 0;
  for (std::size_t k = 0; k < n; ++k) {
    if (ws.of_inlier[k] != main_patch) continue;
    patch.push_back(out.inliers[k]);
    ws.uv[2 * kept] = ws.uv[2 * k], ws.uv[2 * kept + 1] = ws.uv[2 * k + 1];
    ++kept;
  }
  out.inliers.assign(patch.begin(), patch.end());  // a copy: each list keeps its capacity
  return kept;
}

// --- 4. the patch's hull ----------------------------------------------------------------------

// The convex hull (in ws.hull) of the extreme points of each row of the patch along e2: 1 mm
// rows, coarser only for a patch over 8 m long. Within a row's height of the hull of all its
// points, at a fraction of the cost.
void patch_hull(std::size_t kept, SupportPlaneWorkspace& ws) {
  const double* uv = ws.uv.data();
  double lo = std::numeric_limits<double>::infinity(), hi = -lo;
  for (std::size_t k = 0; k < kept; ++k) lo = std::min(lo, uv[2 * k + 1]), hi = std::max(hi, uv[2 * k + 1]);
  constexpr std::size_t kMaxRows = 8192;
  const double row_height = std::max(0.001, (hi - lo) / double(kMaxRows - 2));
  lo = std::floor(lo / row_height) * row_height;  // rows on a fixed grid
  const std::size_t n_rows = std::min(kMaxRows, static_cast<std::size_t>((hi - lo) / row_height) + 1);
  const double inf = std::numeric_limits<double>::infinity();
  auto& rows = ws.rows;
  rows.assign(n_rows, {Eigen::Vector2d(inf, 0.0), Eigen::Vector2d(-inf, 0.0)});  // leftmost, rightmost
  ws.row_of.resize(kept);
  simd::patch_rows(uv, kept, lo, row_height, static_cast<std::int32_t>(n_rows - 1), ws.row_of.data());
  for (std::size_t k = 0; k < kept; ++k) {
    const Eigen::Vector2d f(uv[2 * k], uv[2 * k + 1]);
    auto& row = rows[static_cast<std::size_t>(ws.row_of[k])];
    if (f.x() < row.first.x()) row.first = f;
    if (f.x() > row.second.x()) row.second = f;
  }
  std::vector<Eigen::Vector2d>& flat = ws.flat;
  flat.clear();
  flat.reserve(2 * rows.size());
  for (const auto& r : rows) {
    if (!(r.first.x() <= r.second.x())) continue;  // an empty row
    flat.push_back(r.first);
    flat.push_back(r.second);
  }
  geometry_internal::convex_hull(flat, ws.hull);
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

// --- 5. what stands on it ---------------------------------------------------------------------

// The valid points within (min_height, max_height) of the plane and over its hull, into out.above.
template <class Scalar>
void points_above(PointSpan<Scalar> points, const SupportPlaneParams& p, const Eigen::Vector3d& e1,
                  const Eigen::Vector3d& e2, SupportPlaneWorkspace& ws, SupportPlane& out) {
  ConvexEdges hull{ws.edge_x, ws.edge_y, ws.edge_dx, ws.edge_dy, ws.slab_lo, ws.slab_hi};
  hull.set(ws.hull);
  const PlaneRow plane(out.plane);
  constexpr Index kSlice = 1024;
  Index hits[kSlice];
  const auto n = static_cast<Index>(points.cols());
  for (Index i0 = 0; i0 < n; i0 += kSlice) {
    const std::size_t found = simd::heights_in_band(points.data(), points.outerStride(), i0, std::min(n, i0 + kSlice),
                                                    plane.v, p.min_height, p.max_height, hits);
    for (std::size_t k = 0; k < found; ++k) {
      const auto q = points.col(hits[k]);
      if (!is_valid_point(q)) continue;
      const Eigen::Vector3d qd = q.template cast<double>();
      if (hull.inside(e1.dot(qd), e2.dot(qd))) out.above.push_back(hits[k]);
    }
  }
}

}  // namespace

template <class Scalar>
void find_support_plane(PointSpan<Scalar> points, const SupportPlaneParams& p, SupportPlaneWorkspace& ws,
                        SupportPlane& out) {
  reset(out);
  if (!valid_params(p)) {
    out.status = Status::invalid_argument;
    return;
  }
  const Eigen::Vector3d up = p.up.normalized();
  valid_indices(points, ws.remaining);
  if (static_cast<Index>(ws.remaining.size()) < p.min_inliers) {
    out.status = Status::too_few_points;
    return;
  }
  const std::size_t found = extract_planes(points, p, up, ws);
  out.planes_found = static_cast<int>(found);
  if (found == 0) {
    out.status = Status::degenerate;
    return;
  }
  const std::size_t best = choose_support(ws, found, p.min_relative_size);
  out.plane = ws.planes[best];
  out.inliers.assign(ws.plane_inliers[best].begin(), ws.plane_inliers[best].end());
  out.rms = ws.plane_rms[best];
  const Eigen::Vector3d e1 = out.plane.normal.unitOrthogonal(), e2 = out.plane.normal.cross(e1);
  const std::size_t kept = keep_largest_patch(points, p.extent_cell, e1, e2, ws, out);
  patch_hull(kept, ws);
  points_above(points, p, e1, e2, ws, out);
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
