// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: 2026 surfgrasp contributors
// fit_vs_pcl: RANSAC primitive fits, PCL 1.13's SACSegmentation beside surfgrasp, in one process,
// single-threaded, on the same float clouds. Prints a Markdown table (best of N, wall clock) with
// what each found, since RANSAC libraries stop at different points.
//
//   fit_vs_pcl [--reps 3] [--data DIR]
//
// - plane: SACSegmentation (SACMODEL_PLANE, RANSAC, 1 cm, coefficient refinement on) vs fit_plane
//   (MSAC, 1 cm, 3 least-squares rounds), and vs find_support_plane (the whole support search) on
//   the two table-top frames (the mug scene cropped at z < 1.5 m as PCL's tutorial does).
// - sphere: SACMODEL_SPHERE (5 mm, radius 2-20 cm) vs fit_sphere on a simulated ball capture.
// - cylinder: SACSegmentationFromNormals (SACMODEL_CYLINDER, normal weight 0.1, 5 mm, radius up to
//   10 cm, as PCL's tutorial) vs fit_cylinder on the mug cluster (the points standing on the
//   support plane) and on a simulated can; both given the same normals (PCL's, 2 cm).
// - clusters: EuclideanClusterExtraction (kd-tree built inside the timing, 2 cm, at least 150
//   points) vs euclidean_clusters (kd-tree likewise) and grid_clusters (the organized frame's
//   image grid, window 2) on the points our support search puts above the table of each frame.

#include <pcl/ModelCoefficients.h>
#include <pcl/features/normal_3d.h>
#include <pcl/point_cloud.h>
#include <pcl/point_types.h>
#include <pcl/sample_consensus/method_types.h>
#include <pcl/sample_consensus/model_types.h>
#include <pcl/search/kdtree.h>
#include <pcl/segmentation/extract_clusters.h>
#include <pcl/segmentation/sac_segmentation.h>

#include <cstdio>
#include <cstring>
#include <string>
#include <vector>

#include "bench_common.hpp"
#include "peers/pcl_bridge.hpp"
#include "peers/peer_args.hpp"
#include "peers/pcl_cylinder.hpp"
#include "surfgrasp/fit/primitives.hpp"
#include "surfgrasp/io/cloud.hpp"
#include "surfgrasp/segment/euclidean_clusters.hpp"
#include "surfgrasp/segment/support_plane.hpp"
#include "surfgrasp/sim/objects.hpp"

using namespace surfgrasp;
using bench::best_ms;

namespace {

using PclCloud = pcl::PointCloud<pcl::PointXYZ>;
using PclNormals = pcl::PointCloud<pcl::Normal>;

struct Row {
  std::string stage, cloud;
  long points;
  double pcl_ms, sg_ms;
  std::string pcl_found, sg_found;
};

std::string fmt(const char* f, double a, double b = 0, double c = 0) {
  char buf[160];
  std::snprintf(buf, sizeof buf, f, a, b, c);
  return buf;
}

PclNormals::Ptr normals_of(const PclCloud::Ptr& cloud) {
  pcl::NormalEstimation<pcl::PointXYZ, pcl::Normal> ne;
  ne.setInputCloud(cloud);
  ne.setRadiusSearch(0.02);
  PclNormals::Ptr n(new PclNormals);
  ne.compute(*n);
  return n;
}

Matrix3Xf to_matrix(const PclNormals& n) {
  Matrix3Xf m(3, static_cast<Index>(n.size()));
  for (std::size_t i = 0; i < n.size(); ++i) m.col(static_cast<Index>(i)) = n[i].getNormalVector3fMap();
  return m;
}

}  // namespace

int main(int argc, char** argv) {
  int reps = 3;
  std::string data = SURFGRASP_SHARED_DATA_DIR;
  if (!peer::parse_reps_data(argc, argv, "fit_vs_pcl", reps, data)) return 2;
  std::vector<Row> rows;
  volatile double sink = 0;

  // --- planes on the table-top frames ---------------------------------------------------------
  const struct {
    const char* file;
    float max_z;
  } frames[] = {{"table_scene_mug_stereo_textured.pcd", 1.5f}, {"milk_cartoon_all_small_clorox.pcd", 10.0f}};
  Matrix3Xf mug_cluster;
  for (const auto& fr : frames) {
    io::Cloud cloud;
    if (!io::read_cloud(data + "/" + fr.file, cloud)) {
      std::fprintf(stderr, "fit_vs_pcl: skipping %s\n", fr.file);
      continue;
    }
    const Matrix3Xf pts = peer::finite_subset(cloud.xyz<float>(), fr.max_z);
    const PclCloud::Ptr pc = peer::to_pcl(pts);
    pcl::ModelCoefficients coef;
    pcl::PointIndices inl;
    const double pcl_ms = best_ms(reps, [&] {
      pcl::SACSegmentation<pcl::PointXYZ> seg;
      seg.setOptimizeCoefficients(true);
      seg.setModelType(pcl::SACMODEL_PLANE);
      seg.setMethodType(pcl::SAC_RANSAC);
      seg.setDistanceThreshold(0.01);
      seg.setInputCloud(pc);
      seg.segment(inl, coef);
      sink = sink + coef.values[3];
    });
    PlaneFit f;
    const double sg_ms = best_ms(reps, [&] { f = fit_plane(make_point_span(pts)); });
    rows.push_back({"plane (1 cm)", fr.file, static_cast<long>(pts.cols()), pcl_ms, sg_ms,
                    fmt("%.0f inliers, d %.4f", double(inl.indices.size()), std::abs(coef.values[3])),
                    fmt("%.0f inliers, d %.4f", double(f.inliers.size()), std::abs(f.model.d))});
    SupportPlane sp;
    const double sp_ms = best_ms(reps, [&] { sp = find_support_plane(make_point_span(pts)); });
    rows.push_back({"support plane", fr.file, static_cast<long>(pts.cols()), pcl_ms, sp_ms, "(the plane fit above)",
                    fmt("%.0f inliers, d %.4f, %.0f points above", double(sp.inliers.size()), sp.plane.d,
                        double(sp.above.size()))});
    // Clusters of the points standing on the table, found on the whole organized frame.
    {
      const Matrix3Xf full = cloud.xyz<float>();
      const SupportPlane fsp = find_support_plane(make_point_span(full));
      Matrix3Xf above(3, static_cast<Index>(fsp.above.size()));
      for (std::size_t k = 0; k < fsp.above.size(); ++k) above.col(static_cast<Index>(k)) = full.col(fsp.above[k]);
      const PclCloud::Ptr pa = peer::to_pcl(above);
      std::vector<pcl::PointIndices> pcl_clusters;
      const double pcl_cl = best_ms(reps, [&] {
        pcl::search::KdTree<pcl::PointXYZ>::Ptr tree(new pcl::search::KdTree<pcl::PointXYZ>);
        tree->setInputCloud(pa);
        pcl::EuclideanClusterExtraction<pcl::PointXYZ> ec;
        ec.setClusterTolerance(0.02);
        ec.setMinClusterSize(150);
        ec.setMaxClusterSize(1000000);
        ec.setSearchMethod(tree);
        ec.setInputCloud(pa);
        pcl_clusters.clear();
        ec.extract(pcl_clusters);
      });
      ClusterParams cp;
      cp.tolerance = 0.02f;
      cp.min_size = 150;
      Clusters kd, grid;
      const double kd_ms = best_ms(reps, [&] {
        NeighborIndex<float> tree;
        (void)tree.build(make_point_span(above));
        kd = euclidean_clusters(make_point_span(above), tree, cp);
      });
      const double grid_ms = best_ms(reps, [&] {
        grid = grid_clusters(make_point_span(full), static_cast<Index>(cloud.width), static_cast<Index>(cloud.height),
                             Span<const Index>(fsp.above), cp);
      });
      const auto sizes = [](std::size_t n, std::size_t largest) {
        return fmt("%.0f clusters, largest %.0f", double(n), double(largest));
      };
      const std::string pcl_found = sizes(pcl_clusters.size(), pcl_clusters.empty() ? 0 : pcl_clusters[0].indices.size());
      rows.push_back({"clusters (2 cm), kd-tree", fr.file, static_cast<long>(above.cols()), pcl_cl, kd_ms, pcl_found,
                      sizes(kd.clusters.size(), kd.clusters.empty() ? 0 : kd.clusters[0].indices.size())});
      rows.push_back({"clusters (2 cm), image grid", fr.file, static_cast<long>(above.cols()), pcl_cl, grid_ms,
                      "(the kd-tree clusters above)",
                      sizes(grid.clusters.size(), grid.clusters.empty() ? 0 : grid.clusters[0].indices.size())});
    }
    if (std::string(fr.file).find("mug") != std::string::npos) {
      mug_cluster.resize(3, static_cast<Index>(sp.above.size()));
      for (std::size_t k = 0; k < sp.above.size(); ++k) mug_cluster.col(static_cast<Index>(k)) = pts.col(sp.above[k]);
    }
  }

  // --- sphere and cylinders on object clusters --------------------------------------------------
  sim::ObjectCapture ball, can;
  sim::View view;
  (void)sim::capture_object(sim::find_object_family("ball"), view, 3, sim::CaptureParams{}, ball);
  (void)sim::capture_object(sim::find_object_family("can"), view, 4, sim::CaptureParams{}, can);
  {
    const PclCloud::Ptr pc = peer::to_pcl(ball.cluster);
    pcl::ModelCoefficients coef;
    pcl::PointIndices inl;
    const double pcl_ms = best_ms(reps, [&] {
      pcl::SACSegmentation<pcl::PointXYZ> seg;
      seg.setOptimizeCoefficients(true);
      seg.setModelType(pcl::SACMODEL_SPHERE);
      seg.setMethodType(pcl::SAC_RANSAC);
      seg.setDistanceThreshold(0.005);
      seg.setRadiusLimits(0.02, 0.2);
      seg.setInputCloud(pc);
      seg.segment(inl, coef);
      sink = sink + (coef.values.empty() ? 0.0 : coef.values[3]);
    });
    SphereFit f;
    RansacParams rp;
    rp.threshold = 0.005;
    const double sg_ms = best_ms(reps, [&] { f = fit_sphere(make_point_span(ball.cluster), rp, RadiusLimits{0.02, 0.2}); });
    rows.push_back({"sphere (5 mm)", "simulated ball", static_cast<long>(ball.cluster.cols()), pcl_ms, sg_ms,
                    fmt("%.0f inliers, r %.4f (true %.4f)", double(inl.indices.size()),
                        coef.values.empty() ? 0.0 : coef.values[3], ball.object.size.x()),
                    fmt("%.0f inliers, r %.4f (true %.4f)", double(f.inliers.size()), f.model.radius, ball.object.size.x())});
  }
  const struct {
    const char* name;
    const Matrix3Xf* pts;
  } cyl[] = {{"mug (points above the support)", &mug_cluster}, {"simulated can", &can.cluster}};
  for (const auto& c : cyl) {
    if (c.pts->cols() < 100) continue;
    const PclCloud::Ptr pc = peer::to_pcl(*c.pts);
    const PclNormals::Ptr pn = normals_of(pc);
    const Matrix3Xf nrm = to_matrix(*pn);
    pcl::ModelCoefficients coef;
    pcl::PointIndices inl;
    const double pcl_ms = best_ms(reps, [&] {
      peer::pcl_cylinder(pc, pn, 0.005, 0.0, 0.1, inl, coef);
      sink = sink + (coef.values.empty() ? 0.0 : coef.values[6]);
    });
    CylinderFit f;
    RansacParams rp;
    rp.threshold = 0.005;
    const double sg_ms = best_ms(reps, [&] {
      f = fit_cylinder(make_point_span(*c.pts), make_point_span(nrm), rp, RadiusLimits{0.005, 0.1});
    });
    rows.push_back({"cylinder (5 mm, normals given)", c.name, static_cast<long>(c.pts->cols()), pcl_ms, sg_ms,
                    fmt("%.0f inliers, r %.4f", double(inl.indices.size()), coef.values.empty() ? 0.0 : coef.values[6]),
                    fmt("%.0f inliers, r %.4f", double(f.inliers.size()), f.model.radius)});
  }

  std::printf("| stage | cloud | points | PCL ms | surfgrasp ms | PCL / surfgrasp | PCL found | surfgrasp found |\n");
  std::printf("| --- | --- | --- | --- | --- | --- | --- | --- |\n");
  for (const auto& r : rows)
    std::printf("| %s | %s | %ld | %.2f | %.2f | %.2f | %s | %s |\n", r.stage.c_str(), r.cloud.c_str(), r.points, r.pcl_ms,
                r.sg_ms, r.pcl_ms / r.sg_ms, r.pcl_found.c_str(), r.sg_found.c_str());
  return 0;
}
