// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: 2026 surfgrasp contributors
#include "surfgrasp/fit/box.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <limits>

#include "../geometry/convex_hull.hpp"
#include "fit_detail.hpp"
#include "levenberg_marquardt.hpp"

namespace surfgrasp {

namespace fit_detail {

namespace {
// The residual with c = cos(yaw), s = sin(yaw) given (a pass over the points takes them once),
// its row sparse: the yaw's entry; the face's own is -1, the others 0. Inline in the fit's loops.
inline double residual_row(const double* p, double c, double s, double u, double v, double z, double& dyaw,
                           int& face) {
  const double x = u * c + v * s, y = -u * s + v * c;
  const std::array<double, 5> r = {x - p[1], -p[2] - x, y - p[3], -p[4] - y, z - p[5]};
  face = static_cast<int>(std::max_element(r.begin(), r.end()) - r.begin());
  const std::array<double, 5> d = {y, -y, -x, x, 0.0};
  dyaw = d[static_cast<std::size_t>(face)];
  return r[static_cast<std::size_t>(face)];
}
}  // namespace

double box_residual_row(const double* p, double c, double s, double u, double v, double z, double& dyaw, int& face) {
  return residual_row(p, c, s, u, v, z, dyaw, face);
}

double box_residual(const double* p, double u, double v, double z, double* J, int* face) {
  double dyaw = 0.0;
  int k = 0;
  const double r = residual_row(p, std::cos(p[0]), std::sin(p[0]), u, v, z, dyaw, k);
  if (J) {
    for (int j = 0; j < 6; ++j) J[j] = 0.0;
    J[0] = dyaw;
    J[k + 1] = -1.0;
  }
  if (face) *face = k;
  return r;
}

}  // namespace fit_detail

namespace {

struct PlaneFrame {
  Eigen::Vector3d n, e1, e2, origin;  // origin: on the plane
};

struct BoxParams {
  Eigen::Matrix<double, 6, 1> p = Eigen::Matrix<double, 6, 1>::Zero();  // yaw, s1, s2, s3, s4, h
};

std::size_t quantile_rank(std::size_t n, double q) {
  return static_cast<std::size_t>(std::clamp(q, 0.0, 1.0) * double(n - 1) + 0.5);
}

// The q-quantile of v, reordering v (no copy).
double quantile(std::vector<double>& v, double q) {
  if (v.empty()) return std::numeric_limits<double>::quiet_NaN();
  const std::size_t k = quantile_rank(v.size(), q);
  std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(k), v.end());
  return v[k];
}

// The same of sorted values.
double sorted_quantile(const std::vector<double>& v, double q) {
  return v.empty() ? std::numeric_limits<double>::quiet_NaN() : v[quantile_rank(v.size(), q)];
}

// The extreme of sorted values that has `support` more values within `gap` of it: the edge of
// the surface points along an axis, past which only stray points lie.
double dense_extreme(const std::vector<double>& v, bool upper, std::size_t support, double gap) {
  const std::size_t n = v.size();
  if (n == 0) return std::numeric_limits<double>::quiet_NaN();
  if (n <= support) return upper ? v.back() : v.front();
  if (upper) {
    for (std::size_t i = n - 1; i >= support; --i)
      if (v[i] - v[i - support] < gap) return v[i];
    return v[n / 2];
  }
  for (std::size_t i = 0; i + support < n; ++i)
    if (v[i + support] - v[i] < gap) return v[i];
  return v[n / 2];
}

}  // namespace

namespace fit_detail {
// A partition (nth_element) brings the `need` most extreme values to the end read, in order once
// sorted; when the scan for a dense value runs past them, all of v is sorted. The values read are
// those of the sorted v, so the answer is the full sort's.
double robust_extreme(std::vector<double>& v, bool upper, std::size_t support, double gap, double trim) {
  const std::size_t n = v.size();
  if (n == 0) return std::numeric_limits<double>::quiet_NaN();
  const std::size_t k = quantile_rank(n, upper ? 1.0 - trim : trim);
  const std::size_t need = (upper ? n - k : k + 1) + support + 64;
  if (n > 4 * need) {
    const auto at = static_cast<std::ptrdiff_t>(upper ? n - need : need);
    std::nth_element(v.begin(), v.begin() + at, v.end());
    if (upper) {
      std::sort(v.begin() + at, v.end());
      for (std::size_t i = n - 1; i >= n - need + support; --i)
        if (v[i] - v[i - support] < gap) return std::min(v[i], v[k]);
    } else {
      std::sort(v.begin(), v.begin() + at);
      for (std::size_t i = 0; i + support < need; ++i)
        if (v[i + support] - v[i] < gap) return std::max(v[i], v[k]);
    }
  }
  std::sort(v.begin(), v.end());
  const double e = dense_extreme(v, upper, support, gap);
  const double q = sorted_quantile(v, upper ? 1.0 - trim : trim);
  return upper ? std::min(e, q) : std::max(e, q);
}
}  // namespace fit_detail

namespace {

// Yaws of the smallest rectangles around 2D points, one per edge of their convex hull (the
// minimum-area rectangle has a side on one), smallest area first: at most `count` of them, each
// more than 2 deg (modulo 90 deg) from those before it.
// The points are ws.hull_points (reordered); the yaws go to ws.starts.
void hull_yaws(BoxWorkspace& ws, std::size_t count) {
  geometry_internal::convex_hull(ws.hull_points, ws.hull);
  const std::vector<Eigen::Vector2d>& h = ws.hull;
  std::vector<std::pair<double, double>>& rects = ws.rects;  // (area, yaw)
  rects.clear();
  for (std::size_t i = 0; i < h.size(); ++i) {
    const Eigen::Vector2d d = h[(i + 1) % h.size()] - h[i];
    if (d.norm() < 1e-12) continue;
    const double yaw = std::atan2(d.y(), d.x());
    const double c = std::cos(yaw), s = std::sin(yaw);
    double x0 = 1e300, x1 = -1e300, y0 = 1e300, y1 = -1e300;
    for (const auto& pt : h) {
      const double x = pt.x() * c + pt.y() * s, y = -pt.x() * s + pt.y() * c;
      x0 = std::min(x0, x);
      x1 = std::max(x1, x);
      y0 = std::min(y0, y);
      y1 = std::max(y1, y);
    }
    rects.emplace_back((x1 - x0) * (y1 - y0), yaw);
  }
  std::sort(rects.begin(), rects.end());
  std::vector<double>& yaws = ws.starts;
  yaws.clear();
  constexpr double kQuarter = 0.5 * constants::pi<double>;
  for (const auto& r : rects) {
    if (yaws.size() == count) break;
    bool distinct = true;
    for (const double y : yaws) {
      const double d = std::remainder(r.second - y, kQuarter);
      distinct = distinct && std::abs(d) > 2.0 * constants::pi<double> / 180.0;
    }
    if (distinct) yaws.push_back(r.second);
  }
  if (yaws.empty()) yaws.push_back(0.0);
}

}  // namespace

namespace fit_detail {

// Marks the points whose cell of a `cell`-sized grid holds at least a quarter as many points as a
// typical occupied cell of the surface (the 75th percentile of the counts), and at least 2: the
// points are ws.u, ws.v, ws.z; the marks go to ws.dense.
void dense_points(BoxWorkspace& ws, double cell, bool sorted_keys) {
  const std::vector<double>&X = ws.u, &Y = ws.v, &Z = ws.z;
  const std::size_t m = X.size();
  const auto q = [cell](double v) { return static_cast<std::int64_t>(std::floor(v / cell)); };
  std::vector<std::uint32_t>& count_of = ws.cell_count;
  count_of.assign(m, 0);
  std::vector<std::uint32_t>& counts = ws.counts;
  counts.clear();
  // The cells' counts on a dense grid over the occupied cells' box when it is small (an object's
  // box is a few thousand cells); else by sorting the cells' keys. Both give every point its
  // cell's count and the same multiset of counts.
  std::int64_t lo[3] = {INT64_MAX, INT64_MAX, INT64_MAX}, hi[3] = {INT64_MIN, INT64_MIN, INT64_MIN};
  for (std::size_t k = 0; k < m; ++k) {
    const std::int64_t c[3] = {q(X[k]), q(Y[k]), q(Z[k])};
    for (int d = 0; d < 3; ++d) {
      lo[d] = std::min(lo[d], c[d]);
      hi[d] = std::max(hi[d], c[d]);
    }
  }
  // The box's extent in double: the cell indices' difference could overflow for absurd spans.
  const auto span = [&](int d) { return double(hi[d]) - double(lo[d]) + 1.0; };
  const double cells = m == 0 ? 0.0 : span(0) * span(1) * span(2);
  // (At most max(65536, 8 m) cells: their indices fit 32 bits for any m under 2^29.)
  if (m > 0 && !sorted_keys && cells <= std::max(65536.0, 8.0 * double(m)) && cells <= 4294967295.0) {
    std::vector<std::uint32_t>& cell_of = ws.cell_index;
    cell_of.resize(m);
    const auto nx = static_cast<std::uint64_t>(hi[0] - lo[0] + 1), ny = static_cast<std::uint64_t>(hi[1] - lo[1] + 1);
    std::vector<std::uint32_t>& grid = ws.cell_grid;
    grid.assign(static_cast<std::size_t>(cells), 0);
    for (std::size_t k = 0; k < m; ++k) {
      const auto c = static_cast<std::uint32_t>(static_cast<std::uint64_t>(q(X[k]) - lo[0]) +
                                                nx * (static_cast<std::uint64_t>(q(Y[k]) - lo[1]) +
                                                      ny * static_cast<std::uint64_t>(q(Z[k]) - lo[2])));
      cell_of[k] = c;
      ++grid[c];
    }
    for (std::size_t k = 0; k < m; ++k) count_of[k] = grid[cell_of[k]];
    for (const std::uint32_t c : grid)
      if (c > 0) counts.push_back(c);
  } else {
    std::vector<std::pair<std::uint64_t, std::uint32_t>>& keys = ws.cell_keys;
    keys.resize(m);
    const auto key = [&q](double v) { return static_cast<std::uint64_t>(q(v) + (1 << 20)) & 0x1FFFFFu; };
    for (std::size_t k = 0; k < m; ++k)
      keys[k] = {(key(X[k]) << 42) | (key(Y[k]) << 21) | key(Z[k]), static_cast<std::uint32_t>(k)};
    std::sort(keys.begin(), keys.end());
    for (std::size_t a = 0; a < m;) {
      std::size_t e = a;
      while (e < m && keys[e].first == keys[a].first) ++e;
      for (std::size_t k = a; k < e; ++k) count_of[keys[k].second] = static_cast<std::uint32_t>(e - a);
      counts.push_back(static_cast<std::uint32_t>(e - a));
      a = e;
    }
  }
  if (counts.empty()) {
    ws.dense.assign(m, 0);
    return;
  }
  std::nth_element(counts.begin(), counts.begin() + static_cast<std::ptrdiff_t>(3 * counts.size() / 4), counts.end());
  const std::uint32_t need = std::max<std::uint32_t>(2, counts[3 * counts.size() / 4] / 4);
  ws.dense.resize(m);
  for (std::size_t k = 0; k < m; ++k) ws.dense[k] = count_of[k] >= need;
}

}  // namespace fit_detail

namespace {

bool valid_box_params(const BoxFitParams& prm) {
  return prm.threshold > 0.0 && prm.trim >= 0.0 && prm.trim < 0.5 && prm.edge_gap > 0.0 && prm.edge_support >= 1 &&
         prm.min_face_points >= 1 && prm.refine_rounds >= 0 && prm.side_normal_max > 0.0 && prm.side_normal_max <= 1.0;
}

// The box fit on a known support, as stages over the cluster's points in the support's frame:
//   1. project: the valid points as (u, v) in the plane and z above it;
//   2. starting_yaws: the yaw from the side faces' normals, or the three smallest hull rectangles;
//   3. refine, from each start: the footprint and height from the dense points (start_from), then
//      rounds of inlier selection (select) and Levenberg-Marquardt on the six parameters;
//   4. write: the covariance of the faces seen, the box in the cloud's frame.
template <class Scalar>
class BoxFitter {
 public:
  BoxFitter(PointSpan<Scalar> points, PointSpan<Scalar> normals, const Plane& support, const BoxFitParams& prm,
            BoxWorkspace& ws)
      : points_(points), normals_(normals), support_(support), prm_(prm), ws_(ws), have_normals_(normals.cols() > 0) {}

  void run(BoxFit& out) {
    reset(out);
    out.faces_seen = 0;
    if (!valid_box_params(prm_) || (have_normals_ && normals_.cols() != points_.cols()) ||
        !support_.normal.allFinite() || !std::isfinite(support_.d) || std::abs(support_.normal.norm() - 1.0) > 1e-6) {
      out.status = Status::invalid_argument;
      return;
    }
    if (!project()) {
      out.status = Status::too_few_points;
      return;
    }
    Status st = starting_yaws();
    if (st == Status::ok) st = ws_.starts.size() == 1 ? refine(ws_.starts.front()) : best_start();
    if (st != Status::ok) {
      out.status = st;
      return;
    }
    ss_ = fit_internal::levenberg_marquardt<6>(b_, ws_.inliers, residual_fn(), apply_step, JtJ_,
                                               fit_internal::HoldNothing{}, fit_internal::SparseRows{});
    write(out);
  }

 private:
  static void apply_step(BoxParams& bp, const Eigen::Matrix<double, 6, 1>& step) { bp.p += step; }

  // 1. The valid points (ws.finite) in the support's frame: f_.origin is their centroid dropped
  // onto the plane; ws.u, ws.v along e1, e2 and ws.z up. False for fewer than 10.
  bool project() {
    std::vector<Index>& idx = ws_.finite;
    idx.clear();
    for (Index i = 0; i < static_cast<Index>(points_.cols()); ++i)
      if (is_valid_point(points_.col(i))) idx.push_back(i);
    if (idx.size() < 10) return false;
    f_.n = support_.normal;
    f_.e1 = f_.n.unitOrthogonal();
    f_.e2 = f_.n.cross(f_.e1);
    Eigen::Vector3d centroid = Eigen::Vector3d::Zero();
    for (const Index i : idx) centroid += points_.col(i).template cast<double>();
    centroid /= double(idx.size());
    f_.origin = centroid - (f_.n.dot(centroid) + support_.d) * f_.n;
    m_ = idx.size();
    ws_.u.resize(m_);
    ws_.v.resize(m_);
    ws_.z.resize(m_);
    ws_.side.assign(m_, 1);
    ws_.nu.assign(m_, 0.0);  // the normals' horizontal components
    ws_.nv.assign(m_, 0.0);
    for (std::size_t k = 0; k < m_; ++k) {
      const Eigen::Vector3d d = points_.col(idx[k]).template cast<double>() - f_.origin;
      ws_.u[k] = d.dot(f_.e1);
      ws_.v[k] = d.dot(f_.e2);
      ws_.z[k] = d.dot(f_.n);
    }
    return true;
  }

  // The yaw (modulo 90 deg) on which the side faces' normals agree: the weighted mean of 4a over
  // their azimuths a, where the resultant is at least 0.3 of the weights. Also marks ws.side (a
  // normal within side_normal_max of horizontal) and fills ws.nu, ws.nv.
  bool yaw_from_normals(double& yaw) {
    double sc = 0.0, ss = 0.0, wsum = 0.0;
    Index count = 0;
    for (std::size_t k = 0; k < m_; ++k) {
      const Eigen::Vector3d nn = normals_.col(ws_.finite[k]).template cast<double>();
      if (!nn.allFinite()) {
        ws_.side[k] = 0;
        continue;
      }
      ws_.side[k] = std::abs(nn.dot(f_.n)) < prm_.side_normal_max;
      ws_.nu[k] = nn.dot(f_.e1);
      ws_.nv[k] = nn.dot(f_.e2);
      if (!ws_.side[k]) continue;
      // cos 4a and sin 4a, by doubling the angle twice from the horizontal components (no
      // trigonometry per point).
      const double hu = ws_.nu[k], hv = ws_.nv[k], h2 = hu * hu + hv * hv;
      double c4 = 1.0, s4 = 0.0;  // a = 0 for a vertical normal, as atan2(0, 0)
      if (h2 > 0.0) {
        const double c2 = (hu * hu - hv * hv) / h2, s2 = 2.0 * hu * hv / h2;
        c4 = c2 * c2 - s2 * s2;
        s4 = 2.0 * s2 * c2;
      }
      const double w = 1.0 - nn.dot(f_.n) * nn.dot(f_.n);
      sc += w * c4;
      ss += w * s4;
      wsum += w;
      ++count;
    }
    if (count < prm_.min_face_points || !(std::hypot(sc, ss) > 0.3 * wsum)) return false;
    yaw = 0.25 * std::atan2(ss, sc);
    return true;
  }

  // 2. The yaws to start from, into ws.starts, and the dense points (ws.dense): stray points
  // (flying pixels, leftovers of the segmentation) sit alone in their 1 cm cell and would stretch
  // the hull and the footprint of the faces the view does not show. Without agreeing normals the
  // yaw comes from the hull, where another rectangle can be nearly as small as the smallest (a
  // partial footprint, a few stray points on it): the fit starts from each of the three smallest.
  Status starting_yaws() {
    double yaw = 0.0;
    const bool found = have_normals_ && yaw_from_normals(yaw);
    fit_detail::dense_points(ws_, 0.01);
    if (found) {
      ws_.starts.assign(1, yaw);
      return Status::ok;
    }
    std::vector<Eigen::Vector2d>& q = ws_.hull_points;
    q.clear();
    for (std::size_t k = 0; k < m_; ++k)
      if (ws_.dense[k]) q.emplace_back(ws_.u[k], ws_.v[k]);
    if (q.size() < 3) return Status::too_few_points;
    hull_yaws(ws_, 3);
    return Status::ok;
  }

  // 3a. The footprint and height at yaw0 from the dense points (b_ and footprint_): each extreme
  // the inner one of two robust ones, the last value with edge_support more within edge_gap of it
  // (stray points are sparse) and the trim quantile (the sensor's mixed pixels along a silhouette
  // are a dense sheet, but few).
  Status start_from(double yaw0) {
    const double c = std::cos(yaw0), s = std::sin(yaw0);
    std::vector<double>&Xd = ws_.xd, &Yd = ws_.yd, &Zd = ws_.zd;
    Xd.clear();
    Yd.clear();
    Zd.clear();
    Xd.reserve(m_);
    Yd.reserve(m_);
    Zd.reserve(m_);
    for (std::size_t k = 0; k < m_; ++k)
      if (ws_.dense[k]) {
        Xd.push_back(ws_.u[k] * c + ws_.v[k] * s);
        Yd.push_back(-ws_.u[k] * s + ws_.v[k] * c);
        Zd.push_back(ws_.z[k]);
      }
    if (Xd.size() < 10) return Status::too_few_points;
    const auto extreme = [this](std::vector<double>& v, bool upper) {
      return fit_detail::robust_extreme(v, upper, static_cast<std::size_t>(prm_.edge_support), prm_.edge_gap, prm_.trim);
    };
    b_.p << yaw0, extreme(Xd, true), -extreme(Xd, false), extreme(Yd, true), -extreme(Yd, false), extreme(Zd, true);
    if (!(b_.p(1) + b_.p(2) > 1e-6 && b_.p(3) + b_.p(4) > 1e-6 && b_.p(5) > 1e-6)) return Status::degenerate;
    footprint_ = b_;
    return Status::ok;
  }

  // 3b. The inliers of b_ (ws.inliers, positions into ws.finite) and which faces are frozen. A
  // side face counts as seen when enough inliers lie on it (in dense cells, their normals, when
  // given, agreeing with its outward normal within 45 deg): min_face_points and 15 % of the best
  // seen side's, covering at least a quarter of its length and of the height. The strip of another
  // face's points along a shared edge does not qualify; a face seen at a grazing angle keeps its
  // footprint position, which the top face's edge gives as well.
  void select() {
    std::vector<Index>& inl = ws_.inliers;
    inl.clear();
    for (std::size_t j = 0; j < 4; ++j) {
      ws_.along[j].clear();
      ws_.up[j].clear();
    }
    Index top = 0;
    const double c = std::cos(b_.p(0)), s = std::sin(b_.p(0));
    const std::array<Eigen::Vector2d, 4> outward = {Eigen::Vector2d(c, s), Eigen::Vector2d(-c, -s),
                                                    Eigen::Vector2d(-s, c), Eigen::Vector2d(s, -c)};
    for (std::size_t k = 0; k < m_; ++k) {
      int face = 0;
      double dyaw = 0.0;
      const double r = fit_detail::residual_row(b_.p.data(), c, s, ws_.u[k], ws_.v[k], ws_.z[k], dyaw, face);
      if (std::abs(r) >= prm_.threshold) continue;
      inl.push_back(static_cast<Index>(k));
      if (face == 4) {
        ++top;
        continue;
      }
      const auto j = static_cast<std::size_t>(face);
      if (!ws_.dense[k]) continue;
      if (have_normals_ && !(ws_.side[k] && Eigen::Vector2d(ws_.nu[k], ws_.nv[k]).dot(outward[j]) > 0.7071)) continue;
      const double x = ws_.u[k] * c + ws_.v[k] * s, y = -ws_.u[k] * s + ws_.v[k] * c;
      ws_.along[j].push_back(j < 2 ? y : x);
      ws_.up[j].push_back(ws_.z[k]);
    }
    const auto spread = [](std::vector<double>& v) { return quantile(v, 0.9) - quantile(v, 0.1); };
    std::size_t most = 0;
    for (const auto& a : ws_.along) most = std::max(most, a.size());
    for (std::size_t j = 0; j < 4; ++j) {
      std::vector<double>& along = ws_.along[j];
      const double length = j < 2 ? b_.p(3) + b_.p(4) : b_.p(1) + b_.p(2);
      frozen_[j] = static_cast<Index>(along.size()) < prm_.min_face_points || 20 * along.size() < 3 * most ||
                   spread(along) < 0.25 * length || spread(ws_.up[j]) < 0.25 * b_.p(5);
      if (frozen_[j]) b_.p(static_cast<Index>(j) + 1) = footprint_.p(static_cast<Index>(j) + 1);
    }
    frozen_[4] = top < prm_.min_face_points;
  }

  // Point k's residual and its sparse row (fit_internal::SparseRows): the yaw's entry, and the
  // face's -1 unless it is frozen. A point on a frozen face does not steer the yaw: its yaw entry
  // is 0. (Not the cost's derivative, as the face turns with the yaw: where such points matter, the
  // LM's steps that turn the yaw raise the cost and are rejected, and the rounds keep their first
  // yaw; docs/fitting.md.) The yaw's cosine and sine are taken once per model, not per point.
  double residual(const BoxParams& bp, Index k, double* J, int* cols, int& count) {
    const auto kk = static_cast<std::size_t>(k);
    if (!(bp.p(0) == yaw_of_cs_) || std::signbit(bp.p(0)) != std::signbit(yaw_of_cs_)) {  // -0 too
      yaw_of_cs_ = bp.p(0);
      cos_yaw_ = std::cos(yaw_of_cs_);
      sin_yaw_ = std::sin(yaw_of_cs_);
    }
    int face = 0;
    const double r = fit_detail::residual_row(bp.p.data(), cos_yaw_, sin_yaw_, ws_.u[kk], ws_.v[kk], ws_.z[kk], J[0], face);
    cols[0] = 0;
    count = 1;
    if (frozen_[static_cast<std::size_t>(face)]) {
      J[0] = 0.0;
    } else {
      J[1] = -1.0;
      cols[1] = face + 1;
      count = 2;
    }
    return r;
  }
  auto residual_fn() {
    return [this](const BoxParams& bp, Index k, double* J, int* cols, int& count) { return residual(bp, k, J, cols, count); };
  }

  // 3c. From yaw0: the start, then rounds of selection and LM on a strided subset of the inliers
  // (the final polish in run() takes all of them).
  Status refine(double yaw0) {
    const Status st = start_from(yaw0);
    if (st != Status::ok) return st;
    select();
    std::vector<Index>& inl = ws_.inliers;
    for (int round = 0; round <= prm_.refine_rounds; ++round) {
      if (inl.size() < 6) break;
      ss_ = fit_internal::levenberg_marquardt<6>(
          b_, fit_internal::strided_subset(inl, fit_internal::kRoundPoints, ws_.subset), residual_fn(), apply_step, JtJ_,
          fit_internal::HoldNothing{}, fit_internal::SparseRows{});
      select();
    }
    if (inl.size() < 6 || !b_.p.allFinite() || !(b_.p(1) + b_.p(2) > 0.0 && b_.p(3) + b_.p(4) > 0.0 && b_.p(5) > 0.0))
      return Status::degenerate;
    return Status::ok;
  }

  // 3d. Refine from every start and keep the one with the most inliers (then the lower cost).
  Status best_start() {
    struct Kept {
      BoxParams b, footprint;
      std::array<bool, 5> frozen;
      double ss;
    };
    Kept best{};
    std::vector<Index>& best_inl = ws_.kept;
    std::vector<Index>& inl = ws_.inliers;
    bool have = false;
    Status first = Status::degenerate;
    for (std::size_t t = 0; t < ws_.starts.size(); ++t) {
      const Status st = refine(ws_.starts[t]);
      if (t == 0) first = st;
      if (st != Status::ok) continue;
      if (!have || inl.size() > best_inl.size() || (inl.size() == best_inl.size() && ss_ < best.ss)) {
        best = Kept{b_, footprint_, frozen_, ss_};
        best_inl.assign(inl.begin(), inl.end());
        have = true;
      }
    }
    if (!have) return first;
    b_ = best.b;
    footprint_ = best.footprint;
    frozen_ = best.frozen;
    inl.assign(best_inl.begin(), best_inl.end());  // a copy: each list keeps its capacity
    ss_ = best.ss;
    return Status::ok;
  }

  // 4. The covariance (NaN rows and columns for the faces not seen, and for the yaw when no side
  // was), and the box in the cloud's frame, axis 0 the longer horizontal side.
  void write(BoxFit& out) const {
    const std::vector<Index>& inl = ws_.inliers;
    Eigen::Matrix<double, 6, 6> cov = fit_internal::covariance_from<6>(JtJ_, ss_, inl.size());
    std::uint8_t seen = 0;
    for (int j = 0; j < 5; ++j) {
      if (!frozen_[static_cast<std::size_t>(j)]) {
        seen = static_cast<std::uint8_t>(seen | (1u << j));
        continue;
      }
      cov.row(j + 1).setConstant(std::numeric_limits<double>::quiet_NaN());
      cov.col(j + 1).setConstant(std::numeric_limits<double>::quiet_NaN());
    }
    if ((seen & 15u) == 0) {
      cov.row(0).setConstant(std::numeric_limits<double>::quiet_NaN());
      cov.col(0).setConstant(std::numeric_limits<double>::quiet_NaN());
    }
    const double c = std::cos(b_.p(0)), s = std::sin(b_.p(0));
    const Eigen::Vector3d ex = c * f_.e1 + s * f_.e2, ey = -s * f_.e1 + c * f_.e2;
    const double lx = b_.p(1) + b_.p(2), ly = b_.p(3) + b_.p(4);
    Box& box = out.model;
    box.center = f_.origin + 0.5 * (b_.p(1) - b_.p(2)) * ex + 0.5 * (b_.p(3) - b_.p(4)) * ey + 0.5 * b_.p(5) * f_.n;
    std::array<int, 6> perm = {0, 1, 2, 3, 4, 5};
    std::array<int, 5> face_perm = {0, 1, 2, 3, 4};
    if (ly > lx) {  // new x = old y, new y = -old x
      box.axes.col(0) = ey;
      box.axes.col(1) = -ex;
      box.extents = Eigen::Vector3d(ly, lx, b_.p(5));
      perm = {0, 3, 4, 2, 1, 5};
      face_perm = {2, 3, 1, 0, 4};
    } else {
      box.axes.col(0) = ex;
      box.axes.col(1) = ey;
      box.extents = Eigen::Vector3d(lx, ly, b_.p(5));
    }
    box.axes.col(2) = f_.n;
    for (int i = 0; i < 6; ++i)
      for (int j = 0; j < 6; ++j)
        out.covariance(i, j) = cov(perm[static_cast<std::size_t>(i)], perm[static_cast<std::size_t>(j)]);
    for (int j = 0; j < 5; ++j)
      if (seen & (1u << face_perm[static_cast<std::size_t>(j)]))
        out.faces_seen = static_cast<std::uint8_t>(out.faces_seen | (1u << j));
    out.inliers.reserve(inl.size());
    for (const Index k : inl) out.inliers.push_back(ws_.finite[static_cast<std::size_t>(k)]);
    out.rms = std::sqrt(ss_ / double(inl.size()));
    out.iterations = 0;
  }

  PointSpan<Scalar> points_, normals_;
  const Plane& support_;
  const BoxFitParams& prm_;
  BoxWorkspace& ws_;
  const bool have_normals_;
  PlaneFrame f_{};
  std::size_t m_ = 0;  // valid points
  BoxParams b_{}, footprint_{};
  std::array<bool, 5> frozen_{};
  double ss_ = 0.0;
  Eigen::Matrix<double, 6, 6> JtJ_ = Eigen::Matrix<double, 6, 6>::Zero();
  double yaw_of_cs_ = std::numeric_limits<double>::quiet_NaN(), cos_yaw_ = 1.0, sin_yaw_ = 0.0;
};

template <class Scalar>
void fit_on_plane(PointSpan<Scalar> points, PointSpan<Scalar> normals, const Plane& support, const BoxFitParams& prm,
                  BoxWorkspace& ws, BoxFit& out) {
  BoxFitter<Scalar>(points, normals, support, prm, ws).run(out);
}

}  // namespace

template <class Scalar>
void fit_box(PointSpan<Scalar> points, PointSpan<Scalar> normals, const Plane& support, const BoxFitParams& params,
             BoxWorkspace& ws, BoxFit& out) {
  fit_on_plane(points, normals, support, params, ws, out);
}

template <class Scalar>
BoxFit fit_box(PointSpan<Scalar> points, PointSpan<Scalar> normals, const Plane& support, const BoxFitParams& params) {
  BoxWorkspace ws;
  BoxFit out;
  fit_on_plane(points, normals, support, params, ws, out);
  return out;
}

template <class Scalar>
BoxFit fit_box(PointSpan<Scalar> points, PointSpan<Scalar> normals, const Eigen::Vector3d& viewpoint,
               const BoxFitParams& params, std::uint64_t seed) {
  RansacParams rp;
  rp.threshold = params.threshold;
  rp.seed = seed;
  BoxWorkspace ws;
  BoxFit out;
  PlaneFit& face = ws.face_fit;
  fit_plane(points, rp, ws.face, face);
  if (face.status != Status::ok) {
    out.status = face.status;
    return out;
  }
  Plane support = face.model;
  Eigen::Vector3d centroid = Eigen::Vector3d::Zero();
  Index count = 0;
  for (Index i = 0; i < static_cast<Index>(points.cols()); ++i)
    if (is_valid_point(points.col(i))) {
      centroid += points.col(i).template cast<double>();
      ++count;
    }
  centroid /= double(std::max<Index>(count, 1));
  if (support.normal.dot(viewpoint - centroid) < 0.0) support.normal = -support.normal;
  std::vector<double>& h = ws.heights;
  for (Index i = 0; i < static_cast<Index>(points.cols()); ++i)
    if (is_valid_point(points.col(i))) h.push_back(support.normal.dot(points.col(i).template cast<double>()));
  std::sort(h.begin(), h.end());
  support.d = -dense_extreme(h, false, static_cast<std::size_t>(params.edge_support), params.edge_gap);
  fit_on_plane(points, normals, support, params, ws, out);
  return out;
}

#define SURFGRASP_INSTANTIATE_BOX(S)                                                                    \
  template BoxFit fit_box<S>(PointSpan<S>, PointSpan<S>, const Plane&, const BoxFitParams&);          \
  template void fit_box<S>(PointSpan<S>, PointSpan<S>, const Plane&, const BoxFitParams&, BoxWorkspace&, BoxFit&); \
  template BoxFit fit_box<S>(PointSpan<S>, PointSpan<S>, const Eigen::Vector3d&, const BoxFitParams&, \
                             std::uint64_t);
SURFGRASP_INSTANTIATE_BOX(float)
#if SURFGRASP_WITH_DOUBLE
SURFGRASP_INSTANTIATE_BOX(double)
#endif
#undef SURFGRASP_INSTANTIATE_BOX

}  // namespace surfgrasp
