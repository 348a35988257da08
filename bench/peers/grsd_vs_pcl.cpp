// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: 2026 surfgrasp contributors
// grsd_vs_pcl: the descriptor + classification stage per object cluster, PCL 1.13's
// GRSDEstimation beside surfgrasp, in one process, single-threaded, on the same float clusters
// with the same normals (PCL's, radius 2 cm). Prints a Markdown table (best of N, wall clock).
//
//   grsd_vs_pcl [--reps 5] [--data DIR]
//
// Clusters: a carton-sized box, a can and a ball sampled with 1k, 5k and 20k points, and the real
// carton milk.pcd (13.7k). PCL: GRSDEstimation::compute with voxel = radius = 2.5 cm (it builds
// its kd-trees, voxelizes, runs RSDEstimation per voxel, labels, counts transitions). surfgrasp:
// describe() (grid search, no tree) with the same settings and PCL's RSD, then classify() with the
// shipped model; also the default exact RSD, and GPCSD.

#include <pcl/features/grsd.h>
#include <pcl/features/normal_3d.h>
#include <pcl/point_cloud.h>
#include <pcl/point_types.h>
#include <pcl/search/kdtree.h>

#include <chrono>
#include <cstdio>
#include <cstring>
#include <limits>
#include <string>
#include <vector>

#include "bench_common.hpp"
#include "peers/pcl_bridge.hpp"
#include "peers/peer_args.hpp"
#include "surfgrasp/classify/model_io.hpp"
#include "surfgrasp/io/cloud.hpp"
#include "surfgrasp/sim/shapes.hpp"

using namespace surfgrasp;
using bench::best_ms;

namespace {

using PclCloud = pcl::PointCloud<pcl::PointXYZ>;
using PclNormals = pcl::PointCloud<pcl::Normal>;
using Clock = std::chrono::steady_clock;
volatile double g_sink = 0.0;

struct Cluster {
  std::string name;
  Matrix3Xf pts;
};

}  // namespace

int main(int argc, char** argv) {
  int reps = 5;
  std::string data = SURFGRASP_SHARED_DATA_DIR;
  if (!peer::parse_reps_data(argc, argv, "grsd_vs_pcl", reps, data)) return 2;
  std::vector<Cluster> clusters;
  const Eigen::Isometry3d at = Eigen::Translation3d(0.05, 0.02, 1.1) * Eigen::AngleAxisd(0.5, Eigen::Vector3d(1, 2, 0).normalized());
  for (const Index n : {1000, 5000, 20000}) {
    sim::Rng rng(7);
    const sim::Shape shapes[] = {sim::Shape::box(0.09, 0.07, 0.22, at), sim::Shape::cylinder(0.035, 0.12, true, at),
                                 sim::Shape::sphere(0.06, at)};
    const char* names[] = {"box", "can", "ball"};
    for (int s = 0; s < 3; ++s)
      clusters.push_back({std::string(names[s]) + " " + std::to_string(n / 1000) + "k",
                          sim::sample_surface(shapes[s], n, 0.001, rng).points.cast<float>()});
  }
  io::Cloud milk;
  if (io::read_cloud(data + "/milk.pcd", milk))
    clusters.push_back({"milk.pcd", peer::finite_subset(milk.xyz<float>(), std::numeric_limits<float>::infinity())});

  constexpr double kLeaf = 0.025;
  std::printf("| cluster | points | voxels | PCL GRSD ms | surfgrasp GRSD pcl + classify ms | ratio | GRSD exact + classify ms | ratio | GPCSD + classify ms |\n");
  std::printf("| --- | --- | --- | --- | --- | --- | --- | --- | --- |\n");
  VoxelLabeler<float> labeler;
  for (const auto& c : clusters) {
    const PclCloud::Ptr cloud = peer::to_pcl(c.pts);
    PclNormals::Ptr normals(new PclNormals);
    pcl::NormalEstimation<pcl::PointXYZ, pcl::Normal> ne;
    ne.setInputCloud(cloud);
    ne.setRadiusSearch(0.02);
    ne.compute(*normals);
    Matrix3Xf n(3, c.pts.cols());
    for (Index i = 0; i < c.pts.cols(); ++i) n.col(i) = (*normals)[static_cast<std::size_t>(i)].getNormalVector3fMap();

    const double pcl_ms = best_ms(reps, [&] {
      pcl::GRSDEstimation<pcl::PointXYZ, pcl::Normal, pcl::GRSDSignature21> grsd;
      grsd.setInputCloud(cloud);
      grsd.setInputNormals(normals);
      grsd.setRadiusSearch(kLeaf);
      pcl::PointCloud<pcl::GRSDSignature21> out;
      grsd.compute(out);
      g_sink = g_sink + out[0].histogram[6];
    });
    const auto ours = [&](DescriptorKind kind, RsdMethod method) {
      VoxelLabelParams p;
      p.voxel = p.radius = static_cast<float>(kLeaf);
      p.rsd_method = method;
      const MlpModel& model = builtin_model(kind);
      return best_ms(reps, [&] {
        Descriptor d;
        if (describe(labeler, make_point_span(c.pts), make_point_span(n), kind, p, d) != Status::ok) std::abort();
        g_sink = g_sink + classify(model, d).scores[0];
      });
    };
    const double sg_pcl = ours(DescriptorKind::grsd, RsdMethod::pcl);
    const double sg_exact = ours(DescriptorKind::grsd, RsdMethod::exact);
    const double sg_pc = ours(DescriptorKind::gpcsd, RsdMethod::exact);
    std::printf("| %s | %ld | %d | %.3f | %.3f | %.1f | %.3f | %.1f | %.3f |\n", c.name.c_str(), static_cast<long>(c.pts.cols()),
                labeler.size(), pcl_ms, sg_pcl, pcl_ms / sg_pcl, sg_exact, pcl_ms / sg_exact, sg_pc);
  }
  return 0;
}
