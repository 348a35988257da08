// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: 2026 surfgrasp contributors
// GRSD parity with PCL 1.13: surfgrasp's voxel labels (`pcl` RSD, voxel = radius = 3 cm, PCL's
// settings) against PCL's own pieces assembled the way GRSDEstimation assembles them, but with
// a sorted search (REFERENCE.md: 1.13's GRSDEstimation searches unsorted, so the reference
// normal is whichever neighbour comes first; fixed upstream). Same normals on both sides (PCL's).
// GRSDEstimation itself is run too and its agreement is printed, not asserted.

#include <pcl/features/grsd.h>
#include <pcl/features/normal_3d.h>
#include <pcl/features/rsd.h>
#include <pcl/filters/voxel_grid.h>
#include <pcl/point_cloud.h>
#include <pcl/point_types.h>
#include <pcl/search/kdtree.h>

#include <string>
#include <vector>

#include "peers/pcl_bridge.hpp"
#include "support/catch.hpp"
#include "support/shared_data.hpp"
#include "surfgrasp/descriptors/grsd.hpp"
#include "surfgrasp/io/cloud.hpp"
#include "surfgrasp/sim/shapes.hpp"

using namespace surfgrasp;

namespace {

using PclCloud = pcl::PointCloud<pcl::PointXYZ>;
using PclNormals = pcl::PointCloud<pcl::Normal>;
using Grsd = pcl::GRSDEstimation<pcl::PointXYZ, pcl::Normal, pcl::GRSDSignature21>;

constexpr float kLeaf = 0.03f;  // PCL's GRSD: voxel edge = RSD radius
constexpr float kNormalRadius = 0.015f;

struct Reference {
  std::vector<int> types;             // per voxel, PCL's order
  std::vector<Eigen::Vector3i> cells; // per voxel
  TransitionBins bins{};
};

PclNormals::Ptr pcl_normals(const PclCloud::Ptr& cloud) {
  pcl::NormalEstimation<pcl::PointXYZ, pcl::Normal> ne;
  ne.setInputCloud(cloud);
  ne.setSearchMethod(pcl::search::KdTree<pcl::PointXYZ>::Ptr(new pcl::search::KdTree<pcl::PointXYZ>(true)));
  ne.setRadiusSearch(kNormalRadius);
  PclNormals::Ptr n(new PclNormals);
  ne.compute(*n);
  return n;
}

// GRSDEstimation::computeFeature step by step, with a sorted kd-tree for the RSD.
Reference pcl_grsd_sorted(const PclCloud::Ptr& cloud, const PclNormals::Ptr& normals) {
  PclCloud::Ptr down(new PclCloud);
  pcl::VoxelGrid<pcl::PointXYZ> grid;
  grid.setLeafSize(kLeaf, kLeaf, kLeaf);
  grid.setInputCloud(cloud);
  grid.setSaveLeafLayout(true);
  grid.filter(*down);
  pcl::PointCloud<pcl::PrincipalRadiiRSD> radii;
  pcl::RSDEstimation<pcl::PointXYZ, pcl::Normal, pcl::PrincipalRadiiRSD> rsd;
  rsd.setInputCloud(down);
  rsd.setSearchSurface(cloud);
  rsd.setInputNormals(normals);
  rsd.setSearchMethod(pcl::search::KdTree<pcl::PointXYZ>::Ptr(new pcl::search::KdTree<pcl::PointXYZ>(true)));
  rsd.setRadiusSearch(double(kLeaf));
  rsd.compute(radii);
  Reference ref;
  for (const auto& r : radii.points) ref.types.push_back(Grsd::getSimpleType(r.r_min, r.r_max));
  const Eigen::MatrixXi rel = pcl::getAllNeighborCellIndices();
  int T[6][6] = {};
  for (std::size_t v = 0; v < down->size(); ++v) {
    ref.cells.push_back(grid.getGridCoordinates((*down)[v].x, (*down)[v].y, (*down)[v].z));
    for (const int u : grid.getNeighborCentroidIndices((*down)[v], rel))
      ++T[ref.types[v]][u == -1 ? 5 : ref.types[static_cast<std::size_t>(u)]];
  }
  int b = 0;
  for (int i = 0; i < 6; ++i)
    for (int j = i; j < 6; ++j) ref.bins[static_cast<std::size_t>(b++)] = float(T[i][j] + T[j][i]);
  return ref;
}

TransitionBins pcl_grsd_stock(const PclCloud::Ptr& cloud, const PclNormals::Ptr& normals) {
  Grsd grsd;
  grsd.setInputCloud(cloud);
  grsd.setInputNormals(normals);
  grsd.setRadiusSearch(double(kLeaf));
  pcl::PointCloud<pcl::GRSDSignature21> out;
  grsd.compute(out);
  TransitionBins bins{};
  for (int b = 0; b < kGrsdBins; ++b) bins[static_cast<std::size_t>(b)] = out[0].histogram[b];
  return bins;
}

void check_cloud(const std::string& name, const Matrix3Xf& pts) {
  const PclCloud::Ptr cloud = peer::to_pcl(pts);
  const PclNormals::Ptr normals = pcl_normals(cloud);
  Matrix3Xf n(3, pts.cols());
  for (Index i = 0; i < pts.cols(); ++i) n.col(i) = (*normals)[static_cast<std::size_t>(i)].getNormalVector3fMap();
  const Reference ref = pcl_grsd_sorted(cloud, normals);

  VoxelLabeler<float> labeler;
  VoxelLabelParams p;
  p.voxel = kLeaf;
  p.radius = kLeaf;
  p.rsd_method = RsdMethod::pcl;
  p.compute = LabelSet::rsd;
  REQUIRE(labeler.label(make_point_span(pts), make_point_span(n), p) == Status::ok);
  const TransitionBins mine = grsd(labeler);

  INFO(name);
  REQUIRE(labeler.size() == static_cast<Index>(ref.types.size()));
  Index same_type = 0;
  for (Index v = 0; v < labeler.size(); ++v) {
    const auto uv = static_cast<std::size_t>(v);
    CHECK(labeler.grid().cell(v) == ref.cells[uv]);
    same_type += static_cast<int>(labeler.labels().rsd_label[uv]) == ref.types[uv];
  }
  CHECK(same_type == labeler.size());
  for (int b = 0; b < kGrsdBins; ++b) CHECK(mine[static_cast<std::size_t>(b)] == ref.bins[static_cast<std::size_t>(b)]);

  const TransitionBins stock = pcl_grsd_stock(cloud, normals);
  double diff = 0, total = 0;
  for (int b = 0; b < kGrsdBins; ++b) {
    diff += std::abs(stock[static_cast<std::size_t>(b)] - mine[static_cast<std::size_t>(b)]);
    total += stock[static_cast<std::size_t>(b)];
  }
  WARN(name << ": " << labeler.size() << " voxels, types equal " << same_type << "/" << labeler.size()
            << "; stock GRSDEstimation (unsorted search) differs in L1 by " << diff << " of " << total);
}

Matrix3Xf sample(const sim::Shape& s, Index n, double noise, std::uint64_t seed) {
  sim::Rng rng(seed);
  return sim::sample_surface(s, n, noise, rng).points.cast<float>();
}

}  // namespace

TEST_CASE("GRSD: bin for bin with PCL's GRSD pieces (sorted search)", "[pcl][grsd]") {
  const Eigen::Isometry3d at = Eigen::Translation3d(0.1, -0.05, 0.9) * Eigen::AngleAxisd(0.4, Eigen::Vector3d(1, 1, 0).normalized());
  check_cloud("sphere r=6cm", sample(sim::Shape::sphere(0.06, at), 6000, 0.0005, 1));
  check_cloud("cylinder r=4cm h=15cm", sample(sim::Shape::cylinder(0.04, 0.15, true, at), 8000, 0.0005, 2));
  check_cloud("box 20x10x6cm", sample(sim::Shape::box(0.2, 0.1, 0.06, at), 10000, 0.0005, 3));

  io::Cloud milk;
  if (!test::load_shared("milk.pcd", milk)) return;
  check_cloud("milk.pcd", peer::finite_subset(milk.xyz<float>(), std::numeric_limits<float>::infinity()));
}
