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
// PCL's organized chain, the faster one on a depth frame (REFERENCE: the strongest peer), with its
// estimators made once and fed frame after frame:
// - normals: IntegralImageNormalEstimation (COVARIANCE_MATRIX, max depth change 0.02, smoothing
//   10) on the organized frame (no return: NaN);
// - planes: OrganizedMultiPlaneSegmentation::segmentAndRefine (10 000 inliers, 3 deg, 2 cm); the
//   table is the largest;
// - clusters: OrganizedConnectedComponentSegmentation with EuclideanClusterComparator (1 cm) over
//   the points in no plane (PCL 1.13's setExcludeLabels keeps the labels IN its set: every label
//   but the planes', and UINT_MAX); the objects are the clusters of 150-200000 points whose
//   centroid is 1-50 cm above the table;
// - features and fits per object as in the first chain (the frame's integral-image normals).
// surfgrasp is Pipeline<float>::process with its defaults (the normals on the image grid of these
// organized frames), and again with the normals from a kd-tree. "scene" is the PCL chain's
// stages' counterpart (plane, clusters, features, classify, fit); "frame" adds the grasps.

#include <pcl/ModelCoefficients.h>
#include <pcl/features/grsd.h>
#include <pcl/features/integral_image_normal.h>
#include <pcl/features/normal_3d.h>
#include <pcl/filters/project_inliers.h>
#include <pcl/point_cloud.h>
#include <pcl/point_types.h>
#include <pcl/sample_consensus/method_types.h>
#include <pcl/sample_consensus/model_types.h>
#include <pcl/search/kdtree.h>
#include <pcl/segmentation/extract_clusters.h>
#include <pcl/segmentation/euclidean_cluster_comparator.h>
#include <pcl/segmentation/extract_polygonal_prism_data.h>
#include <pcl/segmentation/organized_connected_component_segmentation.h>
#include <pcl/segmentation/organized_multi_plane_segmentation.h>
#include <pcl/segmentation/sac_segmentation.h>
#include <pcl/surface/convex_hull.h>

#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <limits>
#include <set>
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

// One object's GRSD (normals within 2 cm, or `frame_normals` of the organized chain) and its
// sphere and cylinder fits, timed into t.features and t.fits.
void object_features_and_fits(const PclCloud::Ptr& cloud, const pcl::PointIndices& c, const PclNormals* frame_normals,
                              PclTimes& t) {
  auto t0 = Clock::now();
  PclCloud::Ptr pts(new PclCloud);
  pcl::copyPointCloud(*cloud, c, *pts);
  PclNormals::Ptr normals(new PclNormals);
  if (frame_normals) {
    pcl::copyPointCloud(*frame_normals, c, *normals);
  } else {
    pcl::NormalEstimation<pcl::PointXYZ, pcl::Normal> ne;
    ne.setInputCloud(pts);
    ne.setRadiusSearch(0.02);
    ne.setViewPoint(0.0f, 0.0f, 0.0f);
    ne.compute(*normals);
  }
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
  peer::pcl_cylinder(pts, normals, 0.006, 0.01, 0.3, inl, coef);
  g_sink = g_sink + (coef.values.empty() ? 0.0 : coef.values[6]);
  t.fits += ms_since(t0);
}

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

  for (const pcl::PointIndices& c : clusters) object_features_and_fits(cloud, c, nullptr, t);
  return t;
}

// The organized chain's estimators, made once for every frame.
struct OrganizedChain {
  pcl::IntegralImageNormalEstimation<pcl::PointXYZ, pcl::Normal> ne;
  pcl::OrganizedMultiPlaneSegmentation<pcl::PointXYZ, pcl::Normal, pcl::Label> mps;
  OrganizedChain() {
    ne.setNormalEstimationMethod(ne.COVARIANCE_MATRIX);
    ne.setMaxDepthChangeFactor(0.02f);
    ne.setNormalSmoothingSize(10.0f);
    mps.setMinInliers(10000);
    mps.setAngularThreshold(3.0 * M_PI / 180.0);
    mps.setDistanceThreshold(0.02);
  }
};

// The frame as an organized PCL cloud: width x height, no return (NaN or the origin) as NaN.
PclCloud::Ptr organized_cloud(const Frame& f) {
  PclCloud::Ptr c(new PclCloud);
  c->width = static_cast<std::uint32_t>(f.width);
  c->height = static_cast<std::uint32_t>(f.height);
  c->is_dense = false;
  c->points.resize(static_cast<std::size_t>(f.points.cols()));
  const float nan = std::numeric_limits<float>::quiet_NaN();
  for (Index i = 0; i < f.points.cols(); ++i) {
    const Eigen::Vector3f p = f.points.col(i);
    const bool valid = p.allFinite() && !(p.x() == 0.0f && p.y() == 0.0f && p.z() == 0.0f);
    (*c)[static_cast<std::size_t>(i)] = valid ? pcl::PointXYZ(p.x(), p.y(), p.z()) : pcl::PointXYZ(nan, nan, nan);
  }
  return c;
}

PclTimes run_pcl_organized(OrganizedChain& chain, const PclCloud::Ptr& cloud) {
  PclTimes t;
  auto t0 = Clock::now();
  PclNormals::Ptr normals(new PclNormals);
  chain.ne.setInputCloud(cloud);
  chain.ne.compute(*normals);
  t.features += ms_since(t0);  // the frame's normals: the features' first part

  t0 = Clock::now();
  std::vector<pcl::PlanarRegion<pcl::PointXYZ>, Eigen::aligned_allocator<pcl::PlanarRegion<pcl::PointXYZ>>> regions;
  std::vector<pcl::ModelCoefficients> coefficients;
  std::vector<pcl::PointIndices> plane_inliers, label_indices, boundaries;
  pcl::PointCloud<pcl::Label>::Ptr labels(new pcl::PointCloud<pcl::Label>);
  chain.mps.setInputNormals(normals);
  chain.mps.setInputCloud(cloud);
  chain.mps.segmentAndRefine(regions, coefficients, plane_inliers, labels, label_indices, boundaries);
  t.plane = ms_since(t0);
  if (plane_inliers.empty()) return t;

  t0 = Clock::now();
  std::size_t table = 0;
  for (std::size_t k = 1; k < plane_inliers.size(); ++k)
    if (plane_inliers[k].indices.size() > plane_inliers[table].indices.size()) table = k;
  std::set<std::uint32_t> plane_labels;
  for (const pcl::PointIndices& in : plane_inliers)
    if (!in.indices.empty()) plane_labels.insert((*labels)[static_cast<std::size_t>(in.indices[0])].label);
  auto keep = std::make_shared<std::set<std::uint32_t>>();
  for (std::uint32_t l = 0; l < static_cast<std::uint32_t>(label_indices.size()); ++l)
    if (!plane_labels.count(l)) keep->insert(l);
  keep->insert(std::numeric_limits<std::uint32_t>::max());
  auto comparator = std::make_shared<pcl::EuclideanClusterComparator<pcl::PointXYZ, pcl::Label>>();
  comparator->setInputCloud(cloud);
  comparator->setLabels(labels);
  comparator->setExcludeLabels(keep);
  comparator->setDistanceThreshold(0.01f, false);
  pcl::PointCloud<pcl::Label> cluster_labels;
  std::vector<pcl::PointIndices> clusters;
  pcl::OrganizedConnectedComponentSegmentation<pcl::PointXYZ, pcl::Label> occ(comparator);
  occ.setInputCloud(cloud);
  occ.segment(cluster_labels, clusters);
  // The objects: 150-200000 points, the centroid 1-50 cm above the table (on the camera's side).
  const std::vector<float>& v = coefficients[table].values;
  Eigen::Vector4f plane(v[0], v[1], v[2], v[3]);
  if (plane[3] < 0.0f) plane = -plane;  // the camera (the origin) at a positive height
  std::vector<pcl::PointIndices> objects;
  for (const pcl::PointIndices& c : clusters) {
    if (c.indices.size() < 150 || c.indices.size() > 200000) continue;
    Eigen::Vector3f centroid = Eigen::Vector3f::Zero();
    for (const int i : c.indices) centroid += (*cloud)[static_cast<std::size_t>(i)].getVector3fMap();
    centroid /= float(c.indices.size());
    const float h = plane.head<3>().dot(centroid) + plane[3];
    if (h > 0.01f && h < 0.5f) objects.push_back(c);
  }
  t.clusters = ms_since(t0);
  t.objects = objects.size();
  for (const pcl::PointIndices& c : objects) {
    t.above_points += c.indices.size();
    object_features_and_fits(cloud, c, normals.get(), t);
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
              "scene | grasps | frame | PCL's scene / this scene: kd-tree chain, organized chain (both without the fits) |\n");
  std::printf("| --- | --- | ---: | ---: | ---: | ---: | ---: | ---: | ---: | ---: | ---: | ---: | ---: |\n");
  for (const Frame& f : frames) {
    const PclCloud::Ptr cloud = peer::to_pcl(peer::finite_subset(f.points, std::numeric_limits<float>::infinity()));
    PclTimes pcl_best;
    for (int r = 0; r < reps; ++r) {
      const PclTimes t = run_pcl(cloud);
      if (r == 0 || t.total() < pcl_best.total()) pcl_best = t;
    }
    std::printf("| %s (%zu finite points) | PCL 1.13, kd-tree chain | %zu | %.1f | %.1f (%zu) | %.1f | %.1f | - | %.1f | %.1f | - | - | - |\n",
                f.name.c_str(), cloud->size(), pcl_best.objects, pcl_best.plane, pcl_best.above, pcl_best.above_points,
                pcl_best.clusters, pcl_best.features, pcl_best.fits, pcl_best.total());
    // The organized chain, on the frame as it came (estimators made once; the first run warms up).
    OrganizedChain chain;
    const PclCloud::Ptr organized = organized_cloud(f);
    PclTimes org_best = run_pcl_organized(chain, organized);
    for (int r = 0; r < reps; ++r) {
      const PclTimes t = run_pcl_organized(chain, organized);
      if (r == 0 || t.total() < org_best.total()) org_best = t;
    }
    std::printf("| | PCL 1.13, organized chain | %zu | %.1f | (in clusters: %zu) | %.1f | %.1f | - | %.1f | %.1f | - | - | - |\n",
                org_best.objects, org_best.plane, org_best.above_points, org_best.clusters, org_best.features,
                org_best.fits, org_best.total());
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
      const double ours_without_fits = s.total - s.fit;
      std::printf("| | surfgrasp, normals %s | %zu | %.1f | (in plane) | %.1f | %.1f | %.2f | %.1f | %.1f | %.1f | %.1f | "
                  "%.1f, %.1f (%.1f, %.1f) |\n",
                  grid ? "on the image grid" : "from a kd-tree", best.objects, s.support_plane, s.clusters, s.features,
                  s.classify, s.fit, s.total, best.grasps, best.frame, pcl_best.total() / s.total, org_best.total() / s.total,
                  (pcl_best.total() - pcl_best.fits) / ours_without_fits,
                  (org_best.total() - org_best.fits) / ours_without_fits);
    }
  }
  return 0;
}
