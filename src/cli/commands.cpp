// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: 2026 surfgrasp contributors
#include "commands.hpp"
#include "util.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <iostream>
#include <sstream>

#include <nlohmann/json.hpp>

#include "surfgrasp/core/neighbor_index.hpp"
#include "surfgrasp/features/normals.hpp"
#include "surfgrasp/features/principal_curvature.hpp"
#include "surfgrasp/features/rsd.hpp"
#include "surfgrasp/segment/euclidean_clusters.hpp"

namespace surfgrasp::cli {
namespace {

Vector3<float> parse_xyz(const std::string& s, const char* what) {
  std::istringstream in(s);
  float v[3];
  char c1 = 0, c2 = 0;
  if (!(in >> v[0] >> c1 >> v[1] >> c2 >> v[2]) || c1 != ',' || c2 != ',' || !in.eof() ||
      !std::isfinite(v[0]) || !std::isfinite(v[1]) || !std::isfinite(v[2]))
    throw CommandError{std::string(what) + ": expected x,y,z, got '" + s + "'"};
  return Vector3<float>(v[0], v[1], v[2]);
}

template <class Vec>
double median_of(const Vec& v) {
  std::vector<double> x;
  x.reserve(static_cast<std::size_t>(v.size()));
  for (Eigen::Index i = 0; i < v.size(); ++i)
    if (std::isfinite(v(i))) x.push_back(v(i));
  if (x.empty()) return std::nan("");
  const auto mid = x.begin() + static_cast<std::ptrdiff_t>(x.size() / 2);
  std::nth_element(x.begin(), mid, x.end());
  return *mid;
}

template <class Vec>
double mean_of(const Vec& v) {
  double s = 0;
  std::size_t n = 0;
  for (Eigen::Index i = 0; i < v.size(); ++i)
    if (std::isfinite(v(i))) {
      s += v(i);
      ++n;
    }
  return n ? s / static_cast<double>(n) : std::nan("");
}

void write_csv(const std::string& path, PointSpan<float> pts, const Normals<float>& n,
               const Rsd<float>& r, const PrincipalCurvatures<float>& pc) {
  std::FILE* f = std::fopen(path.c_str(), "wb");
  if (!f) throw CommandError{path + ": cannot open for writing: " + std::strerror(errno)};
  std::fputs("x,y,z,nx,ny,nz,curvature,r_min,r_max,pc1,pc2\n", f);
  for (Index i = 0; i < pts.cols(); ++i) {
    const float v[11] = {pts(0, i), pts(1, i), pts(2, i), n.normals(0, i), n.normals(1, i),
                         n.normals(2, i), n.curvature(i), r.r_min(i), r.r_max(i), pc.pc1(i),
                         pc.pc2(i)};
    for (int j = 0; j < 11; ++j) {
      if (std::isnan(v[j])) std::fputs("nan", f);
      else std::fprintf(f, "%.9g", static_cast<double>(v[j]));
      std::fputc(j == 10 ? '\n' : ',', f);
    }
  }
  const bool wrote = std::ferror(f) == 0;
  if (std::fclose(f) != 0 || !wrote) throw CommandError{path + ": write failed: " + std::strerror(errno)};
}

}  // namespace

int run_features(const FeaturesOptions& o) {
  refuse_overwrite(o.out, {o.cloud}, "--out");
  const io::Cloud cloud = o.cloud.empty() ? demo_cloud() : load_cloud(o.cloud);
  const Matrix3Xf pts = points_in_metres(cloud, o.cloud.empty() ? std::string("demo") : o.cloud);
  const PointSpan<float> span = make_point_span(pts);
  const Vector3<float> vp = parse_xyz(o.viewpoint, "--viewpoint");
  nlohmann::json timing;

  auto t0 = Clock::now();
  NeighborIndex<float> tree;
  const Status built = tree.build(span);
  if (built == Status::empty_input)
    throw CommandError{(o.cloud.empty() ? std::string("demo") : o.cloud) + ": no finite points"};
  check(built, "kd-tree");
  timing["search_build"] = ms_since(t0);

  // Every stage searches point by point (one neighbour list in memory at a time), so a whole
  // 640x480 frame with 2 cm balls needs no gigabyte of stored lists.
  t0 = Clock::now();
  NormalParams np;
  np.viewpoint = vp.cast<double>();
  const Execution exec = Execution::parallel(o.threads);
  const Normals<float> normals =
      o.radius ? estimate_normals(span, RadiusSearch<float>{tree, static_cast<float>(*o.radius), o.max_neighbors}, np, exec)
               : estimate_normals(span, KnnSearch<float>{tree, o.k.value_or(30)}, np, exec);
  check(normals.status, "normals");
  timing["normals"] = ms_since(t0);
  const PointSpan<float> nspan = make_point_span(normals.normals);

  t0 = Clock::now();
  RsdParams rp;
  rp.method = o.rsd_method == "pcl" ? RsdMethod::pcl : RsdMethod::exact;
  rp.radius = o.rsd_radius;
  rp.plane_radius = o.plane_radius;
  rp.subdivisions = o.rsd_subdivisions;
  const Rsd<float> rsd =
      estimate_rsd(span, nspan, RadiusSearch<float>{tree, static_cast<float>(o.rsd_radius), o.max_neighbors}, rp, exec);
  check(rsd.status, "RSD");
  timing["rsd"] = ms_since(t0);

  t0 = Clock::now();
  const PrincipalCurvatures<float> pc =
      o.pc_k ? estimate_principal_curvatures(span, nspan, KnnSearch<float>{tree, *o.pc_k}, exec)
             : estimate_principal_curvatures(
                   span, nspan,
                   RadiusSearch<float>{tree, static_cast<float>(o.pc_radius.value_or(0.02)), o.max_neighbors}, exec);
  check(pc.status, "principal curvatures");
  timing["pc"] = ms_since(t0);

  if (!o.out.empty()) write_csv(o.out, span, normals, rsd, pc);

  nlohmann::json j;
  j["cloud"] = o.cloud.empty() ? nlohmann::json("demo:simulated-kinect") : nlohmann::json(o.cloud);
  j["points"] = pts.cols();
  j["finite_points"] = tree.size();
  j["normals"] = normals.valid;
  j["rsd"] = {{"method", o.rsd_method},
              {"valid", rsd.valid},
              {"r_min_median", number_or_null(median_of(rsd.r_min))},
              {"r_max_median", number_or_null(median_of(rsd.r_max))}};
  j["pc"] = {{"valid", pc.valid},
             {"pc1_mean", number_or_null(mean_of(pc.pc1))},
             {"pc2_mean", number_or_null(mean_of(pc.pc2))}};
  j["timing_ms"] = timing;
  j["threads"] = detail::thread_count(exec, static_cast<Index>(pts.cols()));  // the per-point stages' threads
  print_json(j);
  return 0;
}

int run_clusters(const ClustersOptions& o) {
  const io::Cloud cloud = load_cloud(o.cloud);
  const Matrix3Xf pts = points_in_metres(cloud, o.cloud);
  const PointSpan<float> span = make_point_span(pts);
  NeighborIndex<float> tree;
  const Status built = tree.build(span);
  if (built == Status::empty_input) throw CommandError{o.cloud + ": no finite points"};
  check(built, "kd-tree");
  ClusterParams p;
  p.tolerance = static_cast<float>(o.tolerance);
  p.min_size = o.min_size;
  p.max_size = o.max_size;
  if (p.max_size < p.min_size) throw CommandError{"--max-size is smaller than --min-size"};
  const Clusters cl = euclidean_clusters(span, tree, p);
  check(cl.status, "clusters");
  nlohmann::json arr = nlohmann::json::array();
  for (const Cluster& c : cl.clusters) arr.push_back({{"size", c.indices.size()}, {"indices", c.indices}});
  print_json(nlohmann::json{{"clusters", arr}});
  return 0;
}

}  // namespace surfgrasp::cli
