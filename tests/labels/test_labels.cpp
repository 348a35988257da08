// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: 2026 surfgrasp contributors
// Voxel grid, voxel labels and the global descriptors on analytic surfaces.

#include <algorithm>
#include <map>
#include <random>

#include "support/catch.hpp"
#include "support/features.hpp"
#include "surfgrasp/descriptors/descriptor.hpp"
#include "surfgrasp/sim/shapes.hpp"

using namespace surfgrasp;

namespace {

template <class Scalar>
Matrix3X<Scalar> sample(const sim::Shape& s, Index n, double noise, std::uint64_t seed) {
  sim::Rng rng(seed);
  return sim::sample_surface(s, n, noise, rng).points.cast<Scalar>();
}

// Normals from 1.5 cm balls (orientation does not matter to the labels).
template <class Scalar>
Matrix3X<Scalar> normals_of(const Matrix3X<Scalar>& pts, Scalar radius = Scalar(0.015)) {
  test::Features<Scalar> f;
  const Vector3<Scalar> viewpoint = Vector3<Scalar>::Zero();
  test::compute_normals(pts, radius, viewpoint, f);
  return f.normals.normals;
}

template <class Scalar>
std::map<SurfaceLabel, double> label_fractions(const std::vector<SurfaceLabel>& labels) {
  std::map<SurfaceLabel, double> f;
  for (const auto l : labels) f[l] += 1.0 / static_cast<double>(labels.size());
  return f;
}

double bin_sum(const TransitionBins& b) {
  double s = 0;
  for (const float x : b) s += x;
  return s;
}

}  // namespace

TEST_CASE("VoxelGrid: cells, centroids and the grid radius search", "[labels][grid]") {
  const Matrix3Xd pts = sample<double>(sim::Shape::box(0.3, 0.2, 0.1), 5000, 0.0, 7);
  for (const bool sparse : {false, true}) {
    Matrix3Xd p = pts;
    if (sparse) p.col(0) << 500.0, 500.0, 500.0;  // a far point: the bounding box is too big to index densely
    VoxelGrid<double> grid;
    REQUIRE(grid.build(make_point_span(p), 0.025) == Status::ok);
    Index total = 0;
    for (Index v = 0; v < grid.size(); ++v) {
      Eigen::Vector3d sum = Eigen::Vector3d::Zero();
      for (const Index i : grid.points_of(v)) {
        CHECK(grid.cell_of(p.col(i)) == grid.cell(v));
        sum += p.col(i);
      }
      total += static_cast<Index>(grid.points_of(v).size());
      CHECK((grid.centroid(v) - sum / double(grid.points_of(v).size())).norm() < 1e-12);
      CHECK(grid.find(grid.cell(v)) == v);
      if (v > 0) {  // increasing linear order: z, then y, then x
        const Cell& a = grid.cell(v - 1);
        const Cell& b = grid.cell(v);
        CHECK(std::make_tuple(a.z(), a.y(), a.x()) < std::make_tuple(b.z(), b.y(), b.x()));
      }
    }
    CHECK(total == p.cols());
    CHECK(grid.find(Cell(100000, 0, 0)) == -1);
    // Radius search: the same set as brute force.
    std::vector<Neighbor<double>> out;
    for (const Index q : {3, 999, 4000}) {
      grid.radius(make_point_span(p), p.col(q), 0.03, out);
      std::vector<Index> got, want;
      for (const auto& nb : out) got.push_back(nb.index);
      for (Index i = 0; i < p.cols(); ++i)
        if ((p.col(i) - p.col(q)).squaredNorm() < 0.03 * 0.03) want.push_back(i);
      std::sort(got.begin(), got.end());
      CHECK(got == want);
    }
    // A radius far larger than the grid costs the grid, not (2R / leaf)^3 cells; far queries find nothing.
    grid.radius(make_point_span(p), p.col(5), 1e6, out);
    CHECK(static_cast<Index>(out.size()) == p.cols());
    grid.radius(make_point_span(p), Eigen::Vector3d(1e30, 0, 0), 0.03, out);
    CHECK(out.empty());
  }
}

TEST_CASE("VoxelGrid: the radius search finds the brute-force set", "[labels][grid]") {
  // A float cloud with voxels of every size (a dense blob, a sparse shell, some NaN points), the
  // queries at points, at voxel centroids and off the cloud, with radii of one and two leaves.
  std::mt19937 rng(7);
  std::normal_distribution<float> g(0.0f, 1.0f);
  Matrix3Xf p(3, 6000);
  for (Index i = 0; i < p.cols(); ++i) {
    const Eigen::Vector3f d(g(rng), g(rng), g(rng));
    p.col(i) = i % 3 == 0 ? Eigen::Vector3f(0.02f * d) : Eigen::Vector3f(0.1f * d.normalized() + 0.003f * d);
    if (i % 97 == 0) p(i % 3, i) = std::numeric_limits<float>::quiet_NaN();
  }
  VoxelGrid<float> grid;
  REQUIRE(grid.build(make_point_span(p), 0.025f) == Status::ok);
  std::vector<Neighbor<float>> found_list;
  Index found = 0;
  for (Index q = 0; q < 300; ++q) {
    const Eigen::Vector3f at = q % 3 == 0 ? grid.centroid(q % grid.size()) : q % 3 == 1 ? Eigen::Vector3f(p.col(q * 7 + 1)) : Eigen::Vector3f(0.3f * g(rng), 0.0f, 0.0f);
    if (!is_finite_point(at)) continue;
    const float r = q % 2 ? 0.025f : 0.05f;
    grid.radius(make_point_span(p), at, r, found_list);
    INFO("query " << q);
    // The brute-force set, each with its squared distance.
    std::vector<Index> want;
    for (Index i = 0; i < p.cols(); ++i) {
      if (!is_finite_point(p.col(i))) continue;
      const float dx = p(0, i) - at.x(), dy = p(1, i) - at.y(), dz = p(2, i) - at.z();
      if (dx * dx + dy * dy + dz * dz < r * r) want.push_back(i);
    }
    std::vector<Index> got;
    for (const auto& nb : found_list) {
      got.push_back(nb.index);
      CHECK(nb.sq_dist == Approx((p.col(nb.index) - at).squaredNorm()).epsilon(1e-5));
    }
    std::sort(got.begin(), got.end());
    CHECK(got == want);
    found += static_cast<Index>(got.size());
  }
  CHECK(found > 10000);  // the queries found neighbours, many per voxel
}

TEST_CASE("VoxelGrid: bad input", "[labels][grid]") {
  Matrix3Xf p = Matrix3Xf::Constant(3, 4, std::numeric_limits<float>::quiet_NaN());
  VoxelGrid<float> grid;
  CHECK(grid.build(make_point_span(p), 0.025f) == Status::empty_input);
  CHECK(grid.size() == 0);
  p.col(0) << 0, 0, 0;  // no return: no point
  CHECK(grid.build(make_point_span(p), 0.025f) == Status::empty_input);
  p.col(0) << 0, 0, 0.001f;
  CHECK(grid.build(make_point_span(p), 0.0f) == Status::invalid_argument);
  CHECK(grid.build(make_point_span(p), -1.0f) == Status::invalid_argument);
  CHECK(grid.build(make_point_span(p), std::numeric_limits<float>::quiet_NaN()) == Status::invalid_argument);
  p.col(1) << 1e9f, 0, 0;  // 4e10 cells along x
  CHECK(grid.build(make_point_span(p), 0.025f) == Status::invalid_argument);
  p.col(1) << 0.01f, 0, 0.001f;
  REQUIRE(grid.build(make_point_span(p), 0.025f) == Status::ok);
  CHECK(grid.size() == 1);
  CHECK(grid.points_of(0).size() == 2);
}

TEST_CASE("label rules: thresholds in order, NaN is corner/noise", "[labels]") {
  CHECK(label_from_rsd(0.15, 0.2) == SurfaceLabel::planar);
  CHECK(label_from_rsd(0.03, 0.19) == SurfaceLabel::cylindrical);
  CHECK(label_from_rsd(0.01, 0.05) == SurfaceLabel::corner_noise);
  CHECK(label_from_rsd(0.04, 0.06) == SurfaceLabel::spherical);
  CHECK(label_from_rsd(0.03, 0.12) == SurfaceLabel::edge);
  CHECK(label_from_rsd(std::nan(""), 0.1) == SurfaceLabel::corner_noise);
  CHECK(label_from_curvature(2.0, 1.0) == SurfaceLabel::planar);
  CHECK(label_from_curvature(25.0, 1.0) == SurfaceLabel::cylindrical);
  CHECK(label_from_curvature(1.0, 25.0) == SurfaceLabel::cylindrical);  // any order
  CHECK(label_from_curvature(20.0, 18.0) == SurfaceLabel::spherical);
  CHECK(label_from_curvature(20.0, 9.0) == SurfaceLabel::edge);
  CHECK(label_from_curvature(20.0, 10.0) == SurfaceLabel::edge);  // ratio 0.5 is not above 0.5
  CHECK(label_from_curvature(90.0, 80.0) == SurfaceLabel::corner_noise);
  CHECK(label_from_curvature(80.0, 5.0) == SurfaceLabel::edge);
  CHECK(label_from_curvature(std::nan(""), 1.0) == SurfaceLabel::corner_noise);
  for (int a = 0; a <= 5; ++a)
    for (int b = 0; b <= 5; ++b) {
      CHECK(transition_bin(a, b) == transition_bin(b, a));
      CHECK(transition_bin(a, b) >= 0);
      CHECK(transition_bin(a, b) < kGrsdBins);
    }
  CHECK(transition_bin(0, 0) == 0);
  CHECK(transition_bin(0, 5) == 5);
  CHECK(transition_bin(1, 1) == 6);
  CHECK(transition_bin(5, 5) == 20);
}

TEST_CASE("voxel labels on analytic surfaces", "[labels]") {
  struct Case {
    const char* name;
    sim::Shape shape;
    Index n;
    SurfaceLabel expect;
    double min_fraction_rsd;
    double min_fraction_pc;
  };
  const Case cases[] = {
      {"sphere r=5cm", sim::Shape::sphere(0.05), 8000, SurfaceLabel::spherical, 0.9, 0.9},
      {"cylinder r=4cm uncapped", sim::Shape::cylinder(0.04, 0.2, false), 10000, SurfaceLabel::cylindrical, 0.9, 0.9},
      {"plane 30x30cm", sim::Shape::plane(0.3, 0.3), 10000, SurfaceLabel::planar, 0.95, 0.95},
  };
  for (const auto& c : cases) {
    for (const RsdMethod m : {RsdMethod::exact, RsdMethod::pcl}) {
      INFO(c.name << ", rsd " << (m == RsdMethod::exact ? "exact" : "pcl"));
      const Matrix3Xd pts = sample<double>(c.shape, c.n, 0.0003, 11);
      const Matrix3Xd nrm = normals_of(pts);
      VoxelLabeler<double> labeler;
      VoxelLabelParams p;
      p.rsd_method = m;
      REQUIRE(labeler.label(make_point_span(pts), make_point_span(nrm), p) == Status::ok);
      const auto fr = label_fractions<double>(labeler.labels().rsd_label);
      const auto fp = label_fractions<double>(labeler.labels().pc_label);
      // PCL's biased estimator spreads a sphere's radii (38 / 65 mm at R = 2 cm): its sphere
      // voxels are partly "edge" by PCL's own thresholds; the exact estimator is not.
      const double want_rsd = (m == RsdMethod::pcl && c.expect == SurfaceLabel::spherical) ? 0.5 : c.min_fraction_rsd;
      CHECK(fr.count(c.expect) == 1);
      CHECK(fr.at(c.expect) >= want_rsd);
      CHECK(fp.count(c.expect) == 1);
      CHECK(fp.at(c.expect) >= c.min_fraction_pc);
    }
  }
}

TEST_CASE("descriptors: bin sums, invariance, float vs double", "[labels][descriptor]") {
  const Eigen::Isometry3d pose = Eigen::Translation3d(0.0, 0.0, 1.0) * Eigen::AngleAxisd(0.3, Eigen::Vector3d::UnitY());
  const Matrix3Xd pts = sample<double>(sim::Shape::cylinder(0.035, 0.12, true, pose), 8000, 0.0005, 5);
  const Matrix3Xd nrm = normals_of(pts);
  VoxelLabeler<double> labeler;
  Descriptor g, pc;
  REQUIRE(describe(labeler, make_point_span(pts), make_point_span(nrm), DescriptorKind::grsd, {}, g) == Status::ok);
  REQUIRE(describe(labeler, make_point_span(pts), make_point_span(nrm), DescriptorKind::gpcsd, {}, pc) == Status::ok);
  const Index V = g.voxels;
  REQUIRE(V > 10);
  CHECK(pc.voxels == V);

  SECTION("bin sums: 26 V + the diagonal; the (empty, empty) bin is 0; GPCSD counts sum to <= V") {
    for (const Descriptor* d : {&g, &pc}) {
      TransitionBins t{};
      std::copy_n(d->bins.begin(), kGrsdBins, t.begin());
      double diag = 0;
      for (int i = 0; i < 5; ++i) diag += t[static_cast<std::size_t>(transition_bin(i, i))] / 2.0;
      CHECK(bin_sum(t) == Approx(26.0 * V + diag));
      CHECK(t[20] == 0.0f);
    }
    CHECK(pc.bins[21] + pc.bins[22] + pc.bins[23] <= float(V));
    CHECK(pc.bins[22] > pc.bins[23]);  // a cylinder: more cylindrical than spherical voxels
    std::array<float, kMaxDescriptorBins> x{};
    network_input(pc, x.data());
    double s = 0;
    for (int b = 0; b < kGrsdBins; ++b) s += x[static_cast<std::size_t>(b)];
    CHECK(s == Approx(1.0));
  }

  SECTION("point order does not matter") {
    std::vector<Index> perm(static_cast<std::size_t>(pts.cols()));
    std::iota(perm.begin(), perm.end(), 0);
    std::mt19937 gen(3);
    std::shuffle(perm.begin(), perm.end(), gen);
    Matrix3Xd pp(3, pts.cols()), nn(3, pts.cols());
    for (Index i = 0; i < pts.cols(); ++i) {
      pp.col(i) = pts.col(perm[static_cast<std::size_t>(i)]);
      nn.col(i) = nrm.col(perm[static_cast<std::size_t>(i)]);
    }
    Descriptor g2;
    REQUIRE(describe(labeler, make_point_span(pp), make_point_span(nn), DescriptorKind::grsd, {}, g2) == Status::ok);
    CHECK(g2.bins == g.bins);
  }

  SECTION("a translation by whole voxels gives the same descriptor") {
    Matrix3Xd moved = pts;
    moved.row(0).array() += 0.025 * 8;
    moved.row(2).array() -= 0.025 * 4;
    Descriptor g2;
    REQUIRE(describe(labeler, make_point_span(moved), make_point_span(nrm), DescriptorKind::grsd, {}, g2) == Status::ok);
    for (int b = 0; b < kGrsdBins; ++b) CHECK(g2.bins[static_cast<std::size_t>(b)] == Approx(g.bins[static_cast<std::size_t>(b)]).margin(2));
  }

  SECTION("rotation: the label mix is stable (the grid is axis-aligned, so bins move a little)") {
    const Eigen::Matrix3d R = Eigen::AngleAxisd(1.1, Eigen::Vector3d(1, 2, 3).normalized()).toRotationMatrix();
    const Matrix3Xd rp = R * pts;
    const Matrix3Xd rn = R * nrm;
    REQUIRE(labeler.label(make_point_span(pts), make_point_span(nrm), {}) == Status::ok);
    const auto a = label_fractions<double>(labeler.labels().rsd_label);
    REQUIRE(labeler.label(make_point_span(rp), make_point_span(rn), {}) == Status::ok);
    const auto b = label_fractions<double>(labeler.labels().rsd_label);
    for (const auto& [label, frac] : a) {
      const double other = b.count(label) ? b.at(label) : 0.0;
      CHECK(std::abs(other - frac) < 0.15);
    }
  }

  SECTION("float and double agree") {
    const Matrix3Xf pf = pts.cast<float>();
    const Matrix3Xf nf = nrm.cast<float>();
    VoxelLabeler<float> lf;
    Descriptor gf;
    REQUIRE(describe(lf, make_point_span(pf), make_point_span(nf), DescriptorKind::grsd, {}, gf) == Status::ok);
    CHECK(gf.voxels == V);
    double l1 = 0, total = 0;
    for (int b = 0; b < kGrsdBins; ++b) {
      l1 += std::abs(gf.bins[static_cast<std::size_t>(b)] - g.bins[static_cast<std::size_t>(b)]);
      total += g.bins[static_cast<std::size_t>(b)];
    }
    CHECK(l1 <= 0.02 * total);
  }
}

TEST_CASE("voxel labels: bad input", "[labels]") {
  VoxelLabeler<float> labeler;
  Matrix3Xf pts = Matrix3Xf::Random(3, 100) * 0.05f;
  Matrix3Xf nrm = Matrix3Xf::Constant(3, 100, std::numeric_limits<float>::quiet_NaN());
  Descriptor d;
  SECTION("NaN normals: every voxel corner/noise, NaN estimates") {
    REQUIRE(labeler.label(make_point_span(pts), make_point_span(nrm), {}) == Status::ok);
    for (std::size_t v = 0; v < labeler.labels().rsd_label.size(); ++v) {
      CHECK(labeler.labels().rsd_label[v] == SurfaceLabel::corner_noise);
      CHECK(std::isnan(labeler.labels().r_min[v]));
      CHECK(std::isnan(labeler.labels().k1[v]));
    }
  }
  SECTION("mismatched normals, bad parameters, empty cloud") {
    Matrix3Xf fewer = nrm.leftCols(50);
    CHECK(labeler.label(make_point_span(pts), make_point_span(fewer), {}) == Status::invalid_argument);
    VoxelLabelParams p;
    p.radius = 0;
    CHECK(labeler.label(make_point_span(pts), make_point_span(nrm), p) == Status::invalid_argument);
    p = {};
    p.voxel = -1;
    CHECK(describe(labeler, make_point_span(pts), make_point_span(nrm), DescriptorKind::grsd, p, d) == Status::invalid_argument);
    CHECK(d.voxels == 0);
    Matrix3Xf none(3, 0);
    CHECK(describe(labeler, make_point_span(none), make_point_span(none), DescriptorKind::gpcsd, {}, d) == Status::empty_input);
  }
}

TEST_CASE("transition_histogram: two voxels side by side, counted by hand", "[labels][grsd]") {
  // Two occupied 2.5 cm cells along x, one planar, one cylindrical. Each has 26 neighbour cells:
  // the other one and 25 empty ones. T[planar][cyl] = T[cyl][planar] = 1, T[planar][empty] =
  // T[cyl][empty] = 25, and a bin holds T[i][j] + T[j][i].
  Matrix3Xf pts(3, 2);
  pts.col(0) << 0.0125f, 0.0125f, 1.0125f;
  pts.col(1) << 0.0375f, 0.0125f, 1.0125f;
  VoxelGrid<float> grid;
  REQUIRE(grid.build(make_point_span(pts), 0.025f) == Status::ok);
  REQUIRE(grid.size() == 2);
  const Index planar_voxel = grid.find(grid.cell_of(pts.col(0)));
  REQUIRE(planar_voxel >= 0);
  std::vector<SurfaceLabel> labels(2, SurfaceLabel::cylindrical);
  labels[std::size_t(planar_voxel)] = SurfaceLabel::planar;
  const TransitionBins bins = transition_histogram(grid, Span<const SurfaceLabel>(labels));
  // The upper triangle, row by row: (0,0) is bin 0, (0,5) bin 5, (1,1) bin 6, (5,5) bin 20.
  CHECK(transition_bin(0, 0) == 0);
  CHECK(transition_bin(0, 5) == 5);
  CHECK(transition_bin(1, 1) == 6);
  CHECK(transition_bin(2, 1) == 7);
  CHECK(transition_bin(5, 5) == 20);
  TransitionBins expected{};
  expected[7] = 2;    // planar-cylindrical, both ways
  expected[10] = 25;  // planar-empty
  expected[14] = 25;  // cylindrical-empty
  for (std::size_t b = 0; b < expected.size(); ++b) {
    CAPTURE(b);
    CHECK(bins[b] == expected[b]);
  }
}
