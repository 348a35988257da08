// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: 2026 surfgrasp contributors
// Parity with PCL 1.13 on the same float clouds and the same neighbourhoods: normals, RSD (PCL's
// estimator), principal curvatures, Euclidean clusters, and the neighbour searches themselves.
//
// "The same neighbourhoods": every feature is computed by PCL with its sorted search::KdTree, and
// by surfgrasp from a Neighborhoods filled with that very tree's answers for every point (the
// same indices, order and squared distances that PCL's estimator receives), so the comparison
// measures the estimators and nothing else. The searches are compared on their own in the first
// test case; the on-demand RadiusSearch path is compared end to end in the RSD case.
//
// Every figure (fraction within tolerance, worst error, where) is printed with WARN, so that it
// shows in the log whether the test passes or not.

#include <pcl/features/normal_3d.h>
#include <pcl/features/principal_curvatures.h>
#include <pcl/features/rsd.h>
#include <pcl/point_cloud.h>
#include <pcl/point_types.h>
#include <pcl/search/kdtree.h>
#include <pcl/segmentation/extract_clusters.h>

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <memory>
#include <string>
#include <vector>

#include "bench_common.hpp"
#include "peers/pcl_bridge.hpp"
#include "support/catch.hpp"
#include "support/shared_data.hpp"
#include "surfgrasp/core/neighbor_index.hpp"
#include "surfgrasp/features/normals.hpp"
#include "surfgrasp/features/principal_curvature.hpp"
#include "surfgrasp/features/rsd.hpp"
#include "surfgrasp/io/cloud.hpp"
#include "surfgrasp/segment/euclidean_clusters.hpp"

using namespace surfgrasp;
using peer::finite_subset;
using peer::to_pcl;

namespace {

using PclCloud = pcl::PointCloud<pcl::PointXYZ>;
using PclNormals = pcl::PointCloud<pcl::Normal>;
using PclTree = pcl::search::KdTree<pcl::PointXYZ>;

// --- parameters --------------------------------------------------------------------------------
// Radii are float constants handed to PCL as double(float): PCL squares the double radius and
// rounds to float, surfgrasp squares the float radius in float; with the radius a float both
// give the same bound (the exact square of a float fits a double), and PCL's RSD bins with
// max_dist = the same value surfgrasp uses.
constexpr Index kNormalK = 30;
constexpr float kNormalRadius = 0.015f;
constexpr float kRsdRadii[] = {0.02f, 0.015f};
constexpr Index kRsdSubdivisions = 5;
constexpr float kPlaneRadius = 0.2f;
constexpr float kCurvatureRadius = 0.02f;
constexpr float kClusterTolerances[] = {0.01f, 0.02f};
constexpr Index kRadiusCap = 4096;  // surfgrasp's per-query cap; checked to be unreached

// Acceptance: the brief's figures.
constexpr double kMinFraction = 0.999;
constexpr double kAngleTol = 1e-4;      // rad
constexpr double kCurvatureTol = 1e-4;  // absolute (surface variation is in [0, 1/3])
constexpr double kRsdRelTol = 1e-5;
constexpr double kPcRelTol = 1e-5;
// pc1 / pc2 are compared relative to max(|pcl|, kPcFloor): pc values are >= 0 and ~1e-4 on
// smooth surfaces at 2 cm; below 1e-6 (an almost flat, noise-free patch) a relative error
// means nothing, so the floor turns it into an absolute 1e-11.
constexpr double kPcFloor = 1e-6;
constexpr double kDirectionTol = 1e-4;  // 1 - |dot|
constexpr double kAnisotropic = 1.5;    // the direction is defined where pc1 > 1.5 pc2

// The cloud sizes keep the whole executable well under 30 s on one core.
constexpr Index kSimPoints = 20000;
constexpr std::uint64_t kSimSeed = 7;
constexpr float kSceneMaxZ = 1.5f;  // the mug scene: PCL's tutorial crop
constexpr Index kSceneStride = 4;   // ... then every 4th finite point (deterministic)

// --- clouds ------------------------------------------------------------------------------------
struct TestCloud {
  std::string name;
  Matrix3Xf pts;      // finite points only, the same ones PCL gets
  PclCloud::Ptr pcl;  // those points as PointXYZ
  PclTree::Ptr tree;  // PCL's sorted kd-tree over them (its default search::KdTree)
};

TestCloud make_test_cloud(std::string name, Matrix3Xf pts) {
  TestCloud c;
  c.name = std::move(name);
  c.pts = std::move(pts);
  c.pcl = to_pcl(c.pts);
  c.tree.reset(new PclTree(true));
  c.tree->setInputCloud(c.pcl);
  return c;
}

// A real cloud of ../shared/data: absent, the case reports it (skipped, or failed in CI); present
// but unreadable, the case fails.
bool load_real(const std::string& file, float max_z, Index stride, std::vector<TestCloud>& out) {
  io::Cloud cloud;
  if (!test::load_shared(file, cloud)) return false;
  out.push_back(make_test_cloud(file, finite_subset(cloud.xyz<float>(), max_z, stride)));
  return true;
}

// The benches' seeded scene plus outliers that exercise the too-few-neighbour rules: three lone
// points and one pair 5 mm apart, metres away from the scene (and from each other).
Matrix3Xf sim_cloud() {
  const Matrix3Xf base = bench::bench_cloud(kSimPoints, kSimSeed);
  const float extra[][3] = {{2.0f, 2.0f, 3.0f},
                            {-2.0f, 2.0f, 3.0f},
                            {2.0f, -2.0f, 3.0f},
                            {-2.0f, -2.0f, 3.0f},
                            {-2.0f, -2.0f, 3.005f}};
  const Index n_extra = static_cast<Index>(sizeof extra / sizeof extra[0]);
  Matrix3Xf out(3, base.cols() + n_extra);
  out.leftCols(base.cols()) = base;
  for (Index k = 0; k < n_extra; ++k)
    out.col(base.cols() + k) << extra[k][0], extra[k][1], extra[k][2];
  return out;
}

// The clouds, loaded once per process: the seeded simulated scene (sphere, cylinder, box; the
// benches' cloud, plus outliers), milk.pcd (a segmented carton, Kinect) and the mug scene (stereo,
// organized: NaN points dropped, cropped to z < 1.5 m and subsampled).
const std::vector<TestCloud>& clouds() {
  static const std::vector<TestCloud> all = [] {
    std::vector<TestCloud> v;
    v.push_back(make_test_cloud("bench_cloud(20000)+5 outliers", sim_cloud()));
    load_real("milk.pcd", std::numeric_limits<float>::infinity(), 1, v);
    load_real("table_scene_mug_stereo_textured.pcd", kSceneMaxZ, kSceneStride, v);
    return v;
  }();
  return all;
}

// --- PCL side ----------------------------------------------------------------------------------
enum class Query { knn, radius };

const char* to_string(Query q) { return q == Query::knn ? "knn" : "radius"; }

// Every point's list from PCL's tree, exactly as its estimators get them
// (search::KdTree::nearestKSearch / radiusSearch by index), as a surfgrasp Neighborhoods.
Neighborhoods<float> pcl_lists(const TestCloud& c, Query q, double param) {
  const Index n = static_cast<Index>(c.pts.cols());
  Neighborhoods<float> nb;
  REQUIRE(nb.begin_fill(n, 0) == Status::ok);
  pcl::Indices idx;
  std::vector<float> d2;
  std::vector<Neighbor<float>> list;
  for (Index i = 0; i < n; ++i) {
    const int found = q == Query::knn ? c.tree->nearestKSearch(i, static_cast<int>(param), idx, d2)
                                      : c.tree->radiusSearch(i, param, idx, d2);
    list.resize(static_cast<std::size_t>(found));
    for (int j = 0; j < found; ++j)
      list[static_cast<std::size_t>(j)] = Neighbor<float>{static_cast<Index>(idx[j]), d2[j]};
    REQUIRE(nb.append(list.data(), found) == Status::ok);
  }
  return nb;
}

PclNormals::Ptr pcl_normals(const TestCloud& c, Query q, double param) {
  pcl::NormalEstimation<pcl::PointXYZ, pcl::Normal> ne;
  ne.setInputCloud(c.pcl);
  ne.setSearchMethod(c.tree);
  if (q == Query::knn)
    ne.setKSearch(static_cast<int>(param));
  else
    ne.setRadiusSearch(param);
  ne.setViewPoint(0.0f, 0.0f, 0.0f);
  PclNormals::Ptr out(new PclNormals);
  ne.compute(*out);
  REQUIRE(out->size() == c.pcl->size());
  return out;
}

Matrix3Xf to_matrix(const PclNormals& pn) {
  Matrix3Xf m(3, static_cast<Index>(pn.size()));
  for (std::size_t i = 0; i < pn.size(); ++i)
    m.col(static_cast<Index>(i)) << pn[i].normal_x, pn[i].normal_y, pn[i].normal_z;
  return m;
}

// The normals the RSD and curvature cases share: PCL's, k = 30, on the sorted tree.
struct SharedNormals {
  PclNormals::Ptr pcl;
  Matrix3Xf sg;  // the same values, copied
};

SharedNormals shared_normals(const TestCloud& c) {
  SharedNormals s;
  s.pcl = pcl_normals(c, Query::knn, kNormalK);
  s.sg = to_matrix(*s.pcl);
  return s;
}

// --- bookkeeping -------------------------------------------------------------------------------
// How many compared values are within tolerance, and the worst error and where it occurred.
struct Tally {
  std::size_t count = 0;
  std::size_t within = 0;
  double worst = 0.0;
  Index worst_at = -1;

  void add(double err, double tol, Index i) {
    ++count;
    if (err <= tol) ++within;
    if (std::isnan(err)) err = std::numeric_limits<double>::infinity();
    if (err > worst || worst_at < 0) {
      worst = err;
      worst_at = i;
    }
  }
  double fraction() const { return count == 0 ? 1.0 : static_cast<double>(within) / count; }
  std::size_t outside() const { return count - within; }
};

std::string describe(const Tally& t, double tol) {
  char buf[200];
  std::snprintf(buf, sizeof buf, "%.4f %% within %.0e (%zu of %zu; %zu outside), worst %.3e at #%d",
                100.0 * t.fraction(), tol, t.within, t.count, t.outside(), t.worst,
                static_cast<int>(t.worst_at));
  return buf;
}

double angle_between(const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  return std::atan2(a.cross(b).norm(), a.dot(b));
}

bool finite3(float x, float y, float z) {
  return std::isfinite(x) && std::isfinite(y) && std::isfinite(z);
}

double rel_err(double sg, double pcl, double floor = 0.0) {
  return std::abs(sg - pcl) / std::max(std::abs(pcl), floor);
}

// --- the double-precision oracle of PCL's principal-curvature formula --------------------------
// PCL accumulates the projected-normal covariance in float and solves it with its float closed
// form; surfgrasp works in double. This oracle is independent of both: two passes in double and
// Eigen's iterative (QL) solver. It tells whose error a disagreement is.
struct PcOracle {
  double pc1, pc2;
};

// The same kind of oracle for a normal (two passes in double, Eigen's iterative solver), and how
// well conditioned it is: (lambda1 - lambda0) / lambda2, the gap that a covariance error must
// stay well below for the normal to be defined to 1e-4 rad.
struct NormalOracle {
  Eigen::Vector3d normal;
  double gap;
};

NormalOracle normal_oracle(const Matrix3Xf& pts, Span<const Neighbor<float>> nbrs) {
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  for (const auto& nb : nbrs) mean += pts.col(nb.index).cast<double>();
  mean /= static_cast<double>(nbrs.size());
  Eigen::Matrix3d cov = Eigen::Matrix3d::Zero();
  for (const auto& nb : nbrs) {
    const Eigen::Vector3d d = pts.col(nb.index).cast<double>() - mean;
    cov += d * d.transpose();
  }
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(cov);
  const Eigen::Vector3d ev = es.eigenvalues();
  return {es.eigenvectors().col(0), (ev(1) - ev(0)) / ev(2)};
}

PcOracle pc_oracle(const Matrix3Xf& normals, Index q, Span<const Neighbor<float>> nbrs) {
  const Eigen::Vector3d nq = normals.col(q).cast<double>();
  const Eigen::Matrix3d proj = Eigen::Matrix3d::Identity() - nq * nq.transpose();
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  for (const auto& nb : nbrs) mean += proj * normals.col(nb.index).cast<double>();
  const double n = static_cast<double>(nbrs.size());
  mean /= n;
  Eigen::Matrix3d cov = Eigen::Matrix3d::Zero();
  for (const auto& nb : nbrs) {
    const Eigen::Vector3d d = proj * normals.col(nb.index).cast<double>() - mean;
    cov += d * d.transpose();
  }
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(cov, Eigen::EigenvaluesOnly);
  return {es.eigenvalues()(2) / n, es.eigenvalues()(1) / n};
}

}  // namespace

// -----------------------------------------------------------------------------------------------
TEST_CASE("pcl parity: kNN and radius search return PCL's neighbour sets", "[pcl][search]") {
  for (const TestCloud& c : clouds()) {
    const auto span = make_point_span(c.pts);
    NeighborIndex<float> tree;
    REQUIRE(tree.build(span) == Status::ok);

    {  // kNN, k = 30
      Neighborhoods<float> sg;
      REQUIRE(tree.knn_all(span, kNormalK, sg) == Status::ok);
      const Neighborhoods<float> pc = pcl_lists(c, Query::knn, kNormalK);
      std::size_t same = 0, tie = 0, unexplained = 0;
      double worst_d2 = 0.0;
      std::vector<Index> a, b;
      for (Index i = 0; i < sg.size(); ++i) {
        REQUIRE(sg.count(i) == pc.count(i));
        a.clear();
        b.clear();
        for (const auto& nb : sg[i]) a.push_back(nb.index);
        for (const auto& nb : pc[i]) b.push_back(nb.index);
        // The k-th distances agree even when the sets do not (the tree is exact).
        const float kth_sg = sg[i][sg.count(i) - 1].sq_dist;
        const float kth_pc = pc[i][pc.count(i) - 1].sq_dist;
        worst_d2 = std::max(worst_d2, static_cast<double>(std::abs(kth_sg - kth_pc)));
        std::sort(a.begin(), a.end());
        std::sort(b.begin(), b.end());
        if (a == b) {
          ++same;
          continue;
        }
        // A different set is fine only when the differing points tie at the k-th distance
        // (which of several equidistant points is kept is not specified: surfgrasp keeps the
        // smallest index, FLANN whichever it meets first).
        bool explained = kth_sg == kth_pc;
        for (const auto& nb : sg[i])
          if (!std::binary_search(b.begin(), b.end(), nb.index)) explained &= nb.sq_dist == kth_pc;
        for (const auto& nb : pc[i])
          if (!std::binary_search(a.begin(), a.end(), nb.index)) explained &= nb.sq_dist == kth_sg;
        ++(explained ? tie : unexplained);
      }
      WARN(c.name << " knn k=30: identical sets for " << same << " of " << sg.size() << " points; "
                  << tie << " differ only among points tied at the k-th distance; " << unexplained
                  << " unexplained; worst k-th d^2 difference " << worst_d2);
      CHECK(unexplained == 0);
      CHECK(worst_d2 == 0.0);
    }

    {  // radius 0.02
      const float r = kRsdRadii[0];
      Neighborhoods<float> sg;
      REQUIRE(tree.radius_all(span, r, kRadiusCap, sg) == Status::ok);
      const Neighborhoods<float> pc = pcl_lists(c, Query::radius, static_cast<double>(r));
      std::size_t same = 0, boundary = 0, unexplained = 0, saturated = 0;
      const double r2 = static_cast<double>(r * r);
      std::vector<Index> a, b;
      for (Index i = 0; i < sg.size(); ++i) {
        saturated += sg.saturated(i) ? 1 : 0;
        a.clear();
        b.clear();
        for (const auto& nb : sg[i]) a.push_back(nb.index);
        for (const auto& nb : pc[i]) b.push_back(nb.index);
        std::sort(a.begin(), a.end());
        std::sort(b.begin(), b.end());
        if (a == b) {
          ++same;
          continue;
        }
        // Otherwise only points whose exact squared distance is within a few float ulps of r^2
        // may differ (a one-ulp difference in how d^2 is rounded flips d^2 < r^2).
        bool explained = true;
        const auto near_bound = [&](Index j) {
          const double d2 = (c.pts.col(j) - c.pts.col(i)).cast<double>().squaredNorm();
          return std::abs(d2 - r2) <= 4.0 * std::numeric_limits<float>::epsilon() * r2;
        };
        for (Index j : a)
          if (!std::binary_search(b.begin(), b.end(), j)) explained &= near_bound(j);
        for (Index j : b)
          if (!std::binary_search(a.begin(), a.end(), j)) explained &= near_bound(j);
        ++(explained ? boundary : unexplained);
      }
      WARN(c.name << " radius 0.02 (strict d^2 < r^2 in both): identical sets for " << same
                  << " of " << sg.size() << " points; " << boundary
                  << " differ only at the radius; " << unexplained << " unexplained; " << saturated
                  << " lists hit surfgrasp's cap " << kRadiusCap << "; "
                  << sg.total() / std::max<std::size_t>(1, static_cast<std::size_t>(sg.size()))
                  << " neighbours per point");
      CHECK(unexplained == 0);
      CHECK(boundary == 0);  // docs/parity.md: identical on all clouds
      CHECK(saturated == 0);
    }
  }
}

// -----------------------------------------------------------------------------------------------
TEST_CASE("pcl parity: normals match pcl::NormalEstimation", "[pcl][normals]") {
  for (const TestCloud& c : clouds()) {
    for (const Query q : {Query::knn, Query::radius}) {
      const double param =
          q == Query::knn ? static_cast<double>(kNormalK) : static_cast<double>(kNormalRadius);
      const PclNormals::Ptr pn = pcl_normals(c, q, param);
      const Neighborhoods<float> nb = pcl_lists(c, q, param);
      const Normals<float> sg = estimate_normals(make_point_span(c.pts), nb);
      REQUIRE(sg.status == Status::ok);

      Tally angle, curvature;
      std::size_t both_undefined = 0, defined_only_by_pcl = 0, defined_only_by_sg = 0;
      std::size_t flipped = 0, undefined_ok = 0;
      // Points outside the angle tolerance: is surfgrasp on the double oracle (up to sign), and
      // how ill-conditioned is the neighbourhood there?
      std::size_t outside_sg_on_oracle = 0;
      double outside_worst_gap = 0.0;
      for (Index i = 0; i < c.pts.cols(); ++i) {
        const pcl::Normal& p = (*pn)[static_cast<std::size_t>(i)];
        const bool p_def =
            finite3(p.normal_x, p.normal_y, p.normal_z) && std::isfinite(p.curvature);
        const PointStatus st = sg.point_status[static_cast<std::size_t>(i)];
        const bool s_def = st == PointStatus::ok;
        if (!p_def && !s_def) {
          ++both_undefined;
          // PCL's only failure is fewer than 3 neighbours: surfgrasp must say the same.
          undefined_ok += st == PointStatus::too_few_neighbors ? 1 : 0;
          continue;
        }
        if (p_def != s_def) {
          ++(p_def ? defined_only_by_pcl : defined_only_by_sg);
          continue;
        }
        const Eigen::Vector3d a = sg.normals.col(i).cast<double>();
        const Eigen::Vector3d b(p.normal_x, p.normal_y, p.normal_z);
        const double ang = angle_between(a, b);
        flipped += ang > constants::pi<double> / 2 ? 1 : 0;
        angle.add(ang, kAngleTol, i);
        if (!(ang <= kAngleTol)) {
          const NormalOracle o = normal_oracle(c.pts, nb[i]);
          const double to_oracle = std::acos(std::min(1.0, std::abs(a.normalized().dot(o.normal))));
          outside_sg_on_oracle += to_oracle <= kAngleTol ? 1 : 0;
          outside_worst_gap = std::max(outside_worst_gap, o.gap);
        }
        curvature.add(std::abs(static_cast<double>(sg.curvature(i)) - p.curvature), kCurvatureTol,
                      i);
      }
      WARN(c.name << " normals " << to_string(q) << " " << param << ": angle "
                  << describe(angle, kAngleTol) << " rad; curvature "
                  << describe(curvature, kCurvatureTol) << "; " << flipped
                  << " orientation flips; undefined in both " << both_undefined << " ("
                  << undefined_ok << " too_few_neighbors), defined only by PCL "
                  << defined_only_by_pcl << ", only by surfgrasp " << defined_only_by_sg
                  << "; of the points outside, " << outside_sg_on_oracle
                  << " have surfgrasp within 1e-4 rad of the double oracle, the largest "
                     "eigenvalue gap (l1-l0)/l2 among them is "
                  << outside_worst_gap);
      CHECK(angle.fraction() >= kMinFraction);
      // Every disagreement is PCL's float: there surfgrasp is on the double oracle. (The k = 30
      // neighbourhoods of the simulated cloud's outliers reach metres away and are almost a line,
      // (l1-l0)/l2 ~ 1e-5, below what PCL's one-pass float covariance resolves.)
      CHECK(outside_sg_on_oracle == angle.outside());
      CHECK(curvature.fraction() >= kMinFraction);
      CHECK(undefined_ok == both_undefined);
      // PCL undefined => fewer than 3 neighbours => surfgrasp undefined.
      CHECK(defined_only_by_sg == 0);
      // surfgrasp also refuses collinear neighbourhoods (PCL returns some normal there).
      CHECK(static_cast<double>(defined_only_by_pcl) <= (1.0 - kMinFraction) * c.pts.cols());
    }
  }
}

// -----------------------------------------------------------------------------------------------
TEST_CASE("pcl parity: RsdMethod::pcl matches pcl::RSDEstimation", "[pcl][rsd]") {
  for (const TestCloud& c : clouds()) {
    const SharedNormals normals = shared_normals(c);
    const auto span = make_point_span(c.pts);
    const auto nspan = make_point_span(normals.sg);
    NeighborIndex<float> tree;
    REQUIRE(tree.build(span) == Status::ok);

    for (const float radius : kRsdRadii) {
      pcl::RSDEstimation<pcl::PointXYZ, pcl::Normal, pcl::PrincipalRadiiRSD> est;
      est.setInputCloud(c.pcl);
      est.setInputNormals(normals.pcl);
      est.setSearchMethod(c.tree);
      est.setRadiusSearch(static_cast<double>(radius));
      est.setNrSubdivisions(kRsdSubdivisions);
      est.setPlaneRadius(static_cast<double>(kPlaneRadius));
      pcl::PointCloud<pcl::PrincipalRadiiRSD> out;
      est.compute(out);
      REQUIRE(out.size() == c.pcl->size());

      RsdParams params;
      params.method = RsdMethod::pcl;
      params.radius = radius;
      params.plane_radius = kPlaneRadius;
      params.subdivisions = kRsdSubdivisions;

      // (1) PCL's own lists; (2) surfgrasp's on-demand, unsorted RadiusSearch (what vs_pcl
      // times): the binning does not depend on the order, and every list starts with the
      // nearest point, PCL's reference.
      const Neighborhoods<float> nb = pcl_lists(c, Query::radius, static_cast<double>(radius));
      const Rsd<float> with_pcl_lists = estimate_rsd(span, nspan, nb, params);
      const Rsd<float> on_demand =
          estimate_rsd(span, nspan, RadiusSearch<float>{tree, radius, kRadiusCap, false}, params);
      REQUIRE(with_pcl_lists.status == Status::ok);
      REQUIRE(on_demand.status == Status::ok);

      const struct {
        const char* what;
        const Rsd<float>& sg;
      } runs[] = {{"PCL's lists", with_pcl_lists}, {"on-demand RadiusSearch", on_demand}};
      for (const auto& run : runs) {
        Tally rmin, rmax;
        std::size_t pcl_zero = 0, zero_matched = 0, sg_nan_elsewhere = 0;
        for (Index i = 0; i < c.pts.cols(); ++i) {
          const auto& p = out[static_cast<std::size_t>(i)];
          const PointStatus st = run.sg.point_status[static_cast<std::size_t>(i)];
          if (p.r_min == 0.0f && p.r_max == 0.0f) {  // PCL: fewer than 2 neighbours
            ++pcl_zero;
            zero_matched += st == PointStatus::too_few_neighbors && std::isnan(run.sg.r_min(i)) &&
                                    std::isnan(run.sg.r_max(i))
                                ? 1
                                : 0;
            continue;
          }
          if (st != PointStatus::ok) {
            ++sg_nan_elsewhere;
            continue;
          }
          rmin.add(rel_err(run.sg.r_min(i), p.r_min), kRsdRelTol, i);
          rmax.add(rel_err(run.sg.r_max(i), p.r_max), kRsdRelTol, i);
        }
        WARN(c.name << " RSD pcl R=" << radius << " (" << run.what << "): r_min "
                    << describe(rmin, kRsdRelTol) << " (relative); r_max "
                    << describe(rmax, kRsdRelTol) << "; PCL 0/0 at " << pcl_zero << " points, "
                    << zero_matched << " of them NaN + too_few_neighbors in surfgrasp; "
                    << sg_nan_elsewhere << " other surfgrasp NaN");
        // Bit-identical, as docs/parity.md says: the same bins, the same float arithmetic.
        CHECK(rmin.worst == 0.0);
        CHECK(rmax.worst == 0.0);
        CHECK(rmin.count > 0);
        CHECK(zero_matched == pcl_zero);
        CHECK(sg_nan_elsewhere == 0);
      }
    }
  }
}

// -----------------------------------------------------------------------------------------------
// A NaN normal among the neighbours (normals from a radius search leave NaN at points with fewer
// than 3 neighbours). PCL 1.13's RSDEstimation (computeRSD on squared distances) updates a bin
// with `if (min > angle) min = angle`, which is false for a NaN angle: the neighbour is skipped,
// and surfgrasp skips it too. (PCL's other computeRSD overload, on a surface cloud, uses
// std::min / std::max, which do let NaN into the bin; RSDEstimation does not call it.) So both
// must equal "PCL without that point". At the NaN point itself they differ by design: PCL
// returns the plane radii (0.9 and 1.1 x plane_radius, every bin fails its test), surfgrasp NaN
// + invalid_point.
// Principal curvatures differ by design: PCL's projected-normal centroid takes the NaN in, so
// every point with the NaN point within R gets NaN; surfgrasp leaves the neighbour out (and
// counts only the finite ones), i.e. it gives PCL's values without that point.
TEST_CASE("pcl parity: a NaN neighbour normal is left out by RSD and curvatures",
          "[pcl][rsd][curvature]") {
  // A 15 x 15 patch of a 5 cm sphere, 2.5 mm apart, with exact outward normals.
  constexpr Index side = 15;
  constexpr double sphere_r = 0.05, step = 0.0025;
  Matrix3Xf pts(3, side * side), nrm(3, side * side);
  for (Index a = 0; a < side; ++a)
    for (Index b = 0; b < side; ++b) {
      const Eigen::Vector3d dir =
          Eigen::Vector3d((a - side / 2) * step, (b - side / 2) * step, sphere_r).normalized();
      pts.col(a * side + b) = (Eigen::Vector3d(0, 0, 1) + sphere_r * dir).cast<float>();
      nrm.col(a * side + b) = dir.cast<float>();
    }
  const Index bad = 7 * side + 9;  // two columns off the centre
  nrm.col(bad).setConstant(constants::nan<float>);

  // Without the bad point: the cloud PCL gets for "skip that neighbour".
  Matrix3Xf pts_b(3, pts.cols() - 1), nrm_b(3, pts.cols() - 1);
  pts_b << pts.leftCols(bad), pts.rightCols(pts.cols() - bad - 1);
  nrm_b << nrm.leftCols(bad), nrm.rightCols(nrm.cols() - bad - 1);

  const float radius = kRsdRadii[0];
  const auto pcl_rsd = [&](const TestCloud& tc, const Matrix3Xf& n) {
    PclNormals::Ptr pn(new PclNormals);
    for (Index i = 0; i < n.cols(); ++i) pn->push_back(pcl::Normal(n(0, i), n(1, i), n(2, i)));
    pcl::RSDEstimation<pcl::PointXYZ, pcl::Normal, pcl::PrincipalRadiiRSD> est;
    est.setInputCloud(tc.pcl);
    est.setInputNormals(pn);
    est.setSearchMethod(tc.tree);
    est.setRadiusSearch(static_cast<double>(radius));
    est.setNrSubdivisions(kRsdSubdivisions);
    est.setPlaneRadius(static_cast<double>(kPlaneRadius));
    pcl::PointCloud<pcl::PrincipalRadiiRSD> out;
    est.compute(out);
    return out;
  };
  const TestCloud with = make_test_cloud("patch", pts);
  const TestCloud without = make_test_cloud("patch without the NaN point", pts_b);
  const auto pcl_with = pcl_rsd(with, nrm);
  const auto pcl_without = pcl_rsd(without, nrm_b);
  REQUIRE(pcl_with.size() == static_cast<std::size_t>(pts.cols()));

  RsdParams params;
  params.method = RsdMethod::pcl;
  params.radius = radius;
  params.plane_radius = kPlaneRadius;
  params.subdivisions = kRsdSubdivisions;
  const Neighborhoods<float> nb = pcl_lists(with, Query::radius, static_cast<double>(radius));
  const Rsd<float> sg = estimate_rsd(make_point_span(pts), make_point_span(nrm), nb, params);
  REQUIRE(sg.status == Status::ok);

  Tally skip_semantics;
  std::size_t pcl_changed = 0, has_bad = 0;
  for (Index i = 0; i < pts.cols(); ++i) {
    if (i == bad) continue;
    const auto& q = pcl_without[static_cast<std::size_t>(i < bad ? i : i - 1)];
    const auto& p = pcl_with[static_cast<std::size_t>(i)];
    skip_semantics.add(std::max(rel_err(sg.r_min(i), q.r_min), rel_err(sg.r_max(i), q.r_max)),
                       kRsdRelTol, i);
    bool sees_bad = false;
    for (const auto& e : nb[i]) sees_bad |= e.index == bad;
    has_bad += sees_bad ? 1 : 0;
    const bool changed =
        !(rel_err(p.r_min, q.r_min) <= kRsdRelTol) || !(rel_err(p.r_max, q.r_max) <= kRsdRelTol);
    pcl_changed += changed ? 1 : 0;
  }
  const auto& at_bad = pcl_with[static_cast<std::size_t>(bad)];
  WARN("RSD, one NaN normal in a 225-point sphere patch ("
       << has_bad << " points have it within R): surfgrasp equals PCL-without-that-point "
       << describe(skip_semantics, kRsdRelTol) << "; PCL with the NaN differs from it at "
       << pcl_changed << " points; at the NaN point (by design) PCL gives r_min " << at_bad.r_min
       << ", r_max " << at_bad.r_max << ", surfgrasp " << sg.r_min(bad) << " / "
       << to_string(sg.point_status[static_cast<std::size_t>(bad)]));
  CHECK(has_bad > 0);
  CHECK(skip_semantics.fraction() == 1.0);
  CHECK(pcl_changed == 0);
  CHECK(sg.point_status[static_cast<std::size_t>(bad)] == PointStatus::invalid_point);
  CHECK(std::isnan(sg.r_min(bad)));

  // Principal curvatures on the same patch and the same lists.
  const auto pcl_pc = [&](const TestCloud& tc, const Matrix3Xf& n) {
    PclNormals::Ptr pn(new PclNormals);
    for (Index i = 0; i < n.cols(); ++i) pn->push_back(pcl::Normal(n(0, i), n(1, i), n(2, i)));
    pcl::PrincipalCurvaturesEstimation<pcl::PointXYZ, pcl::Normal, pcl::PrincipalCurvatures> est;
    est.setInputCloud(tc.pcl);
    est.setInputNormals(pn);
    est.setSearchMethod(tc.tree);
    est.setRadiusSearch(static_cast<double>(kCurvatureRadius));
    pcl::PointCloud<pcl::PrincipalCurvatures> out;
    est.compute(out);
    return out;
  };
  const auto pc_with = pcl_pc(with, nrm);
  const auto pc_without = pcl_pc(without, nrm_b);
  const Neighborhoods<float> nb_pc =
      pcl_lists(with, Query::radius, static_cast<double>(kCurvatureRadius));
  const PrincipalCurvatures<float> sg_pc =
      estimate_principal_curvatures(make_point_span(pts), make_point_span(nrm), nb_pc);
  // The allowed error of PCL's float solver, as in the principal-curvature case below.
  const double solver_err = std::sqrt(static_cast<double>(std::numeric_limits<float>::epsilon()));
  Tally pc_skip;
  std::size_t pcl_nan = 0;
  for (Index i = 0; i < pts.cols(); ++i) {
    if (i == bad) continue;
    const auto& q = pc_without[static_cast<std::size_t>(i < bad ? i : i - 1)];
    pcl_nan += std::isnan(pc_with[static_cast<std::size_t>(i)].pc1) ? 1 : 0;
    const double bound = kPcRelTol * std::max<double>(q.pc1, kPcFloor) + solver_err * q.pc1;
    pc_skip.add(std::max(std::abs(sg_pc.pc1(i) - q.pc1), std::abs(sg_pc.pc2(i) - q.pc2)) / bound,
                1.0, i);
  }
  WARN("principal curvatures, the same patch: PCL gives NaN at "
       << pcl_nan
       << " points (the NaN normal within R); surfgrasp equals PCL-without-that-point within "
          "1e-5 rel + sqrt(eps_f) pc1: "
       << describe(pc_skip, 1.0));
  CHECK(pc_skip.fraction() == 1.0);
}

// -----------------------------------------------------------------------------------------------
// The brief's figure, pc1 and pc2 within 1e-5 relative of PCL's, cannot be met on every cloud,
// and the reason is PCL's arithmetic, not surfgrasp's: PCL builds the projected-normal
// covariance in float and solves it with pcl::eigen33, a float closed-form (characteristic
// cubic) solver. That solver loses about half the float digits near a double root (pc1 ~ pc2:
// spheres, noisy planes; seen up to 1e-4 relative, about 0.3 sqrt(FLT_EPSILON)), and, as any
// float solver must, it resolves the small eigenvalue only to ~FLT_EPSILON x pc1 (pc2 << pc1:
// cylinders, where that is > 1e-5 of pc2). Measured on bench_cloud(20000): float covariance +
// an exact solver stays within 2.7e-6 everywhere; pcl::eigen33 on the exact covariance rounded
// to float already fails 17 points, on PCL's float covariance 831.
//
// So the test checks, for >= 99.9 % of the points:
//  - the brief's figure against a double-precision oracle of PCL's formula (pc_oracle: two
//    passes, Eigen's iterative solver), which surfgrasp meets with ~1e-7 (its float output);
//  - against PCL itself: pc1 + pc2 (the trace, which PCL's solver keeps) within 1e-5, and pc1
//    and pc2 each within 1e-5 relative + sqrt(FLT_EPSILON) x pc1 absolute (the solver's error);
//  - the principal direction, |dot| > 1 - 1e-4 where pc1 > 1.5 pc2.
// The brief's figure against PCL is reported (WARN), not required. Relative errors use
// max(|reference|, 1e-6) as denominator (see kPcFloor).
TEST_CASE("pcl parity: principal curvatures match pcl::PrincipalCurvaturesEstimation",
          "[pcl][curvature]") {
  const double solver_err = std::sqrt(static_cast<double>(std::numeric_limits<float>::epsilon()));
  for (const TestCloud& c : clouds()) {
    const SharedNormals normals = shared_normals(c);
    const auto span = make_point_span(c.pts);

    pcl::PrincipalCurvaturesEstimation<pcl::PointXYZ, pcl::Normal, pcl::PrincipalCurvatures> est;
    est.setInputCloud(c.pcl);
    est.setInputNormals(normals.pcl);
    est.setSearchMethod(c.tree);
    est.setRadiusSearch(static_cast<double>(kCurvatureRadius));
    pcl::PointCloud<pcl::PrincipalCurvatures> out;
    est.compute(out);
    REQUIRE(out.size() == c.pcl->size());

    const Neighborhoods<float> nb =
        pcl_lists(c, Query::radius, static_cast<double>(kCurvatureRadius));
    const PrincipalCurvatures<float> sg =
        estimate_principal_curvatures(span, make_point_span(normals.sg), nb);
    REQUIRE(sg.status == Status::ok);

    Tally pc1, pc2, dir, trace, pc1_model, pc2_model;
    Tally pcl_oracle1, pcl_oracle2, sg_oracle1, sg_oracle2;
    std::size_t too_few = 0, pcl_nan = 0;
    for (Index i = 0; i < c.pts.cols(); ++i) {
      const auto& p = out[static_cast<std::size_t>(i)];
      const PointStatus st = sg.point_status[static_cast<std::size_t>(i)];
      if (st == PointStatus::too_few_neighbors) {  // surfgrasp needs 3, PCL computes anyway
        ++too_few;
        continue;
      }
      if (!std::isfinite(p.pc1) || !std::isfinite(p.pc2)) {
        ++pcl_nan;
        continue;
      }
      const double s1 = sg.pc1(i), s2 = sg.pc2(i), p1 = p.pc1, p2 = p.pc2;
      pc1.add(rel_err(s1, p1, kPcFloor), kPcRelTol, i);
      pc2.add(rel_err(s2, p2, kPcFloor), kPcRelTol, i);
      trace.add(rel_err(s1 + s2, p1 + p2, kPcFloor), kPcRelTol, i);
      // In units of the allowed error, so the tolerance is 1.
      pc1_model.add(std::abs(s1 - p1) / (kPcRelTol * std::max(p1, kPcFloor) + solver_err * p1), 1.0,
                    i);
      pc2_model.add(std::abs(s2 - p2) / (kPcRelTol * std::max(p2, kPcFloor) + solver_err * p1), 1.0,
                    i);

      const PcOracle o = pc_oracle(normals.sg, i, nb[i]);
      pcl_oracle1.add(rel_err(p1, o.pc1, kPcFloor), kPcRelTol, i);
      pcl_oracle2.add(rel_err(p2, o.pc2, kPcFloor), kPcRelTol, i);
      sg_oracle1.add(rel_err(s1, o.pc1, kPcFloor), kPcRelTol, i);
      sg_oracle2.add(rel_err(s2, o.pc2, kPcFloor), kPcRelTol, i);

      if (p.pc1 > kAnisotropic * p.pc2) {
        const Eigen::Vector3d a = sg.direction.col(i).cast<double>().normalized();
        const Eigen::Vector3d b = Eigen::Vector3d(p.principal_curvature_x, p.principal_curvature_y,
                                                  p.principal_curvature_z)
                                      .normalized();
        dir.add(1.0 - std::abs(a.dot(b)), kDirectionTol, i);
      }
    }
    const bool brief_met = pc1.fraction() >= kMinFraction && pc2.fraction() >= kMinFraction;
    WARN(c.name << " principal curvatures R=" << kCurvatureRadius
                << ", surfgrasp vs PCL (relative to max(|pcl|, 1e-6)): pc1 "
                << describe(pc1, kPcRelTol) << "; pc2 " << describe(pc2, kPcRelTol)
                << " -> the brief's 99.9 % figure is "
                << (brief_met ? "met" : "NOT met (PCL's float solver, see above)") << "; pc1 + pc2 "
                << describe(trace, kPcRelTol) << "; pc1 within 1e-5 rel + sqrt(eps_f) pc1 "
                << describe(pc1_model, 1.0) << "; pc2 within the same " << describe(pc2_model, 1.0)
                << "; direction (1 - |dot|, where pc1 > 1.5 pc2) " << describe(dir, kDirectionTol)
                << "; " << too_few << " points with < 3 neighbours (surfgrasp NaN), " << pcl_nan
                << " PCL NaN");
    WARN(c.name << " principal curvatures vs the double-precision oracle: surfgrasp pc1 "
                << describe(sg_oracle1, kPcRelTol) << "; surfgrasp pc2 "
                << describe(sg_oracle2, kPcRelTol) << "; PCL pc1 "
                << describe(pcl_oracle1, kPcRelTol) << "; PCL pc2 "
                << describe(pcl_oracle2, kPcRelTol));
    CHECK(sg_oracle1.fraction() >= kMinFraction);
    CHECK(sg_oracle2.fraction() >= kMinFraction);
    // docs/parity.md: within 8e-8 of the double-precision oracle at every point, the directions
    // parallel at every point that has one.
    CHECK(sg_oracle1.worst < 1e-6);
    CHECK(sg_oracle2.worst < 1e-6);
    CHECK(trace.fraction() >= kMinFraction);
    CHECK(pc1_model.fraction() >= kMinFraction);
    CHECK(pc2_model.fraction() >= kMinFraction);
    CHECK(dir.fraction() == 1.0);
    CHECK(pcl_nan == 0);
  }
}

// -----------------------------------------------------------------------------------------------
TEST_CASE("pcl parity: euclidean_clusters matches pcl::EuclideanClusterExtraction",
          "[pcl][clusters]") {
  for (const TestCloud& c : clouds()) {
    const auto span = make_point_span(c.pts);
    NeighborIndex<float> tree;
    REQUIRE(tree.build(span) == Status::ok);
    for (const float tol : kClusterTolerances) {
      pcl::EuclideanClusterExtraction<pcl::PointXYZ> ec;
      ec.setClusterTolerance(static_cast<double>(tol));
      ec.setMinClusterSize(1);
      ec.setMaxClusterSize(static_cast<pcl::uindex_t>(std::numeric_limits<Index>::max()));
      ec.setSearchMethod(PclTree::Ptr(new PclTree(false)));  // extract()'s own default
      ec.setInputCloud(c.pcl);
      std::vector<pcl::PointIndices> pcl_clusters;
      ec.extract(pcl_clusters);

      ClusterParams params;
      params.tolerance = tol;
      params.min_size = 1;
      const Clusters sg = euclidean_clusters(span, tree, params);
      REQUIRE(sg.status == Status::ok);

      // Both sort largest first, but PCL's std::sort leaves equal sizes in any order: compare
      // in one canonical order (size descending, then smallest index), indices ascending.
      std::vector<std::vector<Index>> a, b;
      for (const Cluster& k : sg.clusters) a.push_back(k.indices);
      for (const pcl::PointIndices& k : pcl_clusters) {
        b.emplace_back(k.indices.begin(), k.indices.end());
        std::sort(b.back().begin(), b.back().end());
      }
      const auto canonical = [](const std::vector<Index>& x, const std::vector<Index>& y) {
        return x.size() != y.size() ? x.size() > y.size() : x.front() < y.front();
      };
      std::sort(a.begin(), a.end(), canonical);
      std::sort(b.begin(), b.end(), canonical);
      std::size_t same = 0, singletons = 0;
      for (std::size_t k = 0; k < std::min(a.size(), b.size()); ++k) {
        same += a[k] == b[k] ? 1 : 0;
        singletons += a[k].size() == 1 ? 1 : 0;
      }
      WARN(c.name << " clusters tolerance " << tol << ": surfgrasp " << a.size() << ", PCL "
                  << b.size() << " clusters (largest " << (a.empty() ? 0 : a.front().size())
                  << " points, " << singletons << " singletons); " << same
                  << " identical index sets");
      REQUIRE(a.size() == b.size());
      std::size_t size_mismatch = 0;
      for (std::size_t k = 0; k < a.size(); ++k)
        size_mismatch += a[k].size() != b[k].size() ? 1 : 0;
      CHECK(size_mismatch == 0);
      CHECK(same == a.size());
    }
  }
}
