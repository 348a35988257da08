// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: 2026 surfgrasp contributors
// pipeline_vs_pcl: one table-top frame through the chain PCL 1.13 offers, and through surfgrasp's
// Pipeline, in one process, single-threaded, on the same float frames. Prints a Markdown table
// (per stage, the best of N frames, wall clock) with what each found.
//
//   pipeline_vs_pcl [--reps 3] [--data DIR]
//
// The PCL chain is PCL's table-top recipe, with the parameters surfgrasp's scene analysis uses:
// - plane: SACSegmentation (SACMODEL_PLANE, RANSAC, 1 cm, at most 1000 iterations, coefficient
//   refinement) on the frame's finite points;
// - points above it: ProjectInliers, ConvexHull of the inliers, ExtractPolygonalPrismData
//   (1-50 cm above the table's hull, surfgrasp's object band);
// - clusters: EuclideanClusterExtraction (kd-tree built inside, 2 cm, 150-200000 points);
// - features, per cluster: NormalEstimation (kd-tree, 2 cm) and GRSDEstimation (2.5 cm);
// - fits, per cluster: SACSegmentation SACMODEL_SPHERE and SACSegmentationFromNormals
//   SACMODEL_CYLINDER (RANSAC, 6 mm, radius 1-30 cm, normal weight 0.1, 10000 iterations). PCL has
//   no classifier, so it fits both; it has no box model and no grasps.
// surfgrasp is Pipeline<float>::process with its defaults (the normals on the image grid of these
// organized frames), and again with the normals from a kd-tree. "scene" is the PCL chain's
// stages' counterpart (plane, clusters, features, classify, fit); "frame" adds the grasps.

#include <pcl/ModelCoefficients.h>
#include <pcl/features/grsd.h>
#include <pcl/features/normal_3d.h>
#include <pcl/filters/project_inliers.h>
#include <pcl/point_cloud.h>
#include <pcl/point_types.h>
#include <pcl/sample_consensus/method_types.h>
#include <pcl/sample_consensus/model_types.h>
#include <pcl/search/kdtree.h>
#include <pcl/segmentation/extract_clusters.h>
#include <pcl/segmentation/extract_polygonal_prism_data.h>
#include <pcl/segmentation/sac_segmentation.h>
#include <pcl/surface/convex_hull.h>

#include <chrono>
#include <cstdio>
#include <cstring>
#include <string>
#include <vector>

#include "peers/pcl_bridge.hpp"
#include "peers/peer_args.hpp"
#include "peers/pcl_cylinder.hpp"
#include "surfgrasp/io/cloud.hpp"
#include "surfgrasp/pipeline.hpp"
#include "surfgrasp/sim/scenes.hpp"

using namespace surfgrasp;

namespace {

using PclCloud = pcl::PointCloud<pcl::PointXYZ>;
using PclNormals = pcl::PointCloud<pcl::Normal>;
using Clock = std::chrono::steady_clock;
volatile double g_sink = 0.0;

double ms_since(Clock::time_point t0) {
  return std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
}

struct Frame {
  std::string name;
  Matrix3Xf points;
  Index width = 0, height = 0;
};

struct PclTimes {
  double plane = 0, above = 0, clusters = 0, features = 0, fits = 0;
  double total() const { return plane + above + clusters + features + fits; }
  std::size_t objects = 0;
  std::size_t above_points = 0;
};

PclTimes run_pcl(const PclCloud::Ptr& cloud) {
  PclTimes t;
  auto t0 = Clock::now();
  pcl::ModelCoefficients::Ptr plane(new pcl::ModelCoefficients);
  pcl::PointIndices::Ptr inliers(new pcl::PointIndices);
  {
    pcl::SACSegmentation<pcl::PointXYZ> seg;
    seg.setOptimizeCoefficients(true);
    seg.setModelType(pcl::SACMODEL_PLANE);
    seg.setMethodType(pcl::SAC_RANSAC);
    seg.setDistanceThreshold(0.01);
    seg.setMaxIterations(1000);
    seg.setInputCloud(cloud);
    seg.segment(*inliers, *plane);
  }
  t.plane = ms_since(t0);
  if (inliers->indices.size() < 100) return t;

  t0 = Clock::now();
  pcl::PointIndices::Ptr above(new pcl::PointIndices);
  {
    PclCloud::Ptr projected(new PclCloud);
    pcl::ProjectInliers<pcl::PointXYZ> proj;
    proj.setModelType(pcl::SACMODEL_PLANE);
    proj.setInputCloud(cloud);
    proj.setIndices(inliers);
    proj.setModelCoefficients(plane);
    proj.filter(*projected);
    PclCloud::Ptr hull(new PclCloud);
    pcl::ConvexHull<pcl::PointXYZ> ch;
    ch.setInputCloud(projected);
    ch.setDimension(2);
    ch.reconstruct(*hull);
    pcl::ExtractPolygonalPrismData<pcl::PointXYZ> prism;
    prism.setInputCloud(cloud);
    prism.setInputPlanarHull(hull);
    prism.setHeightLimits(0.01, 0.5);
    prism.segment(*above);
  }
  t.above = ms_since(t0);
  t.above_points = above->indices.size();

  t0 = Clock::now();
  std::vector<pcl::PointIndices> clusters;
  {
    pcl::search::KdTree<pcl::PointXYZ>::Ptr tree(new pcl::search::KdTree<pcl::PointXYZ>);
    tree->setInputCloud(cloud, pcl::IndicesConstPtr(new pcl::Indices(above->indices)));
    pcl::EuclideanClusterExtraction<pcl::PointXYZ> ec;
    ec.setClusterTolerance(0.02);
    ec.setMinClusterSize(150);
    ec.setMaxClusterSize(200000);
    ec.setSearchMethod(tree);
    ec.setInputCloud(cloud);
    ec.setIndices(above);
    ec.extract(clusters);
  }
  t.clusters = ms_since(t0);
  t.objects = clusters.size();

  for (const pcl::PointIndices& c : clusters) {
    t0 = Clock::now();
    PclCloud::Ptr pts(new PclCloud);
    pcl::copyPointCloud(*cloud, c, *pts);
    PclNormals::Ptr normals(new PclNormals);
    pcl::NormalEstimation<pcl::PointXYZ, pcl::Normal> ne;
    ne.setInputCloud(pts);
    ne.setRadiusSearch(0.02);
    ne.setViewPoint(0.0f, 0.0f, 0.0f);
    ne.compute(*normals);
    pcl::GRSDEstimation<pcl::PointXYZ, pcl::Normal, pcl::GRSDSignature21> grsd;
    grsd.setInputCloud(pts);
    grsd.setInputNormals(normals);
    grsd.setRadiusSearch(0.025);
    pcl::PointCloud<pcl::GRSDSignature21> descriptor;
    grsd.compute(descriptor);
    g_sink = g_sink + (descriptor.empty() ? 0.0 : descriptor[0].histogram[6]);
    t.features += ms_since(t0);

    t0 = Clock::now();
    pcl::ModelCoefficients coef;
    pcl::PointIndices inl;
    {
      pcl::SACSegmentation<pcl::PointXYZ> seg;
      seg.setOptimizeCoefficients(true);
      seg.setModelType(pcl::SACMODEL_SPHERE);
      seg.setMethodType(pcl::SAC_RANSAC);
      seg.setDistanceThreshold(0.006);
      seg.setRadiusLimits(0.01, 0.3);
      seg.setMaxIterations(10000);
      seg.setInputCloud(pts);
      seg.segment(inl, coef);
      g_sink = g_sink + (coef.values.empty() ? 0.0 : coef.values[3]);
    }
    {
      peer::pcl_cylinder(pts, normals, 0.006, 0.01, 0.3, inl, coef);
      g_sink = g_sink + (coef.values.empty() ? 0.0 : coef.values[6]);
    }
    t.fits += ms_since(t0);
  }
  return t;
}

struct OurTimes {
  SceneTiming scene{};
  double grasps = 0, frame = 0;
  std::size_t objects = 0;
};

OurTimes run_ours(Pipeline<float>& p, const Frame& f) {
  OurTimes t;
  const auto t0 = Clock::now();
  if (p.process(make_point_span(f.points), f.width, f.height) != Status::ok) return t;
  t.frame = ms_since(t0);
  t.scene = p.timing().scene;
  t.grasps = p.timing().grasps;
  t.objects = p.scene().objects.size();
  return t;
}

}  // namespace

int main(int argc, char** argv) {
  int reps = 3;
  std::string data = SURFGRASP_SHARED_DATA_DIR;
  if (!peer::parse_reps_data(argc, argv, "pipeline_vs_pcl", reps, data)) return 2;
  if (reps < 1) reps = 1;
  std::vector<Frame> frames;
  for (const char* file : {"table_scene_mug_stereo_textured.pcd", "milk_cartoon_all_small_clorox.pcd"}) {
    io::Cloud c;
    if (!io::read_cloud(data + "/" + file, c)) {
      std::fprintf(stderr, "pipeline_vs_pcl: skipping %s\n", file);
      continue;
    }
    frames.push_back({file, c.xyz<float>(), Index(c.width), Index(c.height)});
  }
  for (const std::uint64_t seed : {1u, 2u, 3u}) {
    sim::TableScene s;
    if (sim::make_table_scene(seed, {}, s) != Status::ok) continue;
    frames.push_back({"simulated, seed " + std::to_string(seed), s.frame.points.cast<float>(), s.frame.width,
                      s.frame.height});
  }

  std::printf("| frame | chain | objects | plane | points above | clusters | features | classify | fits | "
              "scene | grasps | frame | PCL scene / this scene |\n");
  std::printf("| --- | --- | ---: | ---: | ---: | ---: | ---: | ---: | ---: | ---: | ---: | ---: | ---: |\n");
  for (const Frame& f : frames) {
    const PclCloud::Ptr cloud = peer::to_pcl(peer::finite_subset(f.points, std::numeric_limits<float>::infinity()));
    PclTimes pcl_best;
    for (int r = 0; r < reps; ++r) {
      const PclTimes t = run_pcl(cloud);
      if (r == 0 || t.total() < pcl_best.total()) pcl_best = t;
    }
    std::printf("| %s (%zu finite points) | PCL 1.13 | %zu | %.1f | %.1f (%zu) | %.1f | %.1f | - | %.1f | %.1f | - | - | 1 |\n",
                f.name.c_str(), cloud->size(), pcl_best.objects, pcl_best.plane, pcl_best.above, pcl_best.above_points,
                pcl_best.clusters, pcl_best.features, pcl_best.fits, pcl_best.total());
    for (const bool grid : {true, false}) {
      PipelineParams params;
      params.scene.grid_normals = grid;
      Pipeline<float> p(jaco2_arm(), params);
      (void)run_ours(p, f);  // the first frame sizes the workspaces
      OurTimes best;
      for (int r = 0; r < reps; ++r) {
        const OurTimes t = run_ours(p, f);
        if (r == 0 || t.frame < best.frame) best = t;
      }
      const SceneTiming& s = best.scene;
      std::printf("| | surfgrasp, normals %s | %zu | %.1f | (in plane) | %.1f | %.1f | %.2f | %.1f | %.1f | %.1f | %.1f | %.1f |\n",
                  grid ? "on the image grid" : "from a kd-tree", best.objects, s.support_plane, s.clusters, s.features,
                  s.classify, s.fit, s.total, best.grasps, best.frame, pcl_best.total() / s.total);
    }
  }
  return 0;
}
