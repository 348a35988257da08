// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: 2026 surfgrasp contributors
// Where the principal-curvature label thresholds come from. Primitives (planes, cylinders and
// spheres of household radii, box edges) are rendered by the simulated Kinect v1 at 1.0, 1.25
// and 1.5 m from many views; every voxel of the object cluster gets its true surface type from
// the analytic shape, and the curvatures kappa_1 >= kappa_2 (1/m) that the GPCSD labelling
// measures at it (default settings). Prints their quantiles per type as a Markdown table
// (docs/labels.md quotes it).
//
//   build/release/examples/pc_thresholds

#include <algorithm>
#include <cstdio>
#include <vector>

#include <surfgrasp/descriptors/cluster_describer.hpp>
#include <surfgrasp/sim/objects.hpp>

using namespace surfgrasp;

namespace {

struct Samples {
  std::vector<double> k1, k2, ratio;
};

double quantile(std::vector<double> v, double q) {
  if (v.empty()) return std::nan("");
  std::sort(v.begin(), v.end());
  return v[static_cast<std::size_t>(q * double(v.size() - 1))];
}

enum Truth { planar, cylindrical, spherical, edge, other };
const char* kTruthName[] = {"planar", "cylindrical", "spherical", "edge"};

}  // namespace

int main() {
  Samples by_type[4];
  sim::Rng rng(2024);
  ClusterDescriber<float> describer;
  const DescriptorSettings settings;
  for (int trial = 0; trial < 180; ++trial) {
    const int kind = trial % 3;  // 0: box (faces and edges), 1: cylinder, 2: sphere
    sim::Shape shape;
    const double yaw = rng.uniform(0, 6.283);
    Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
    if (kind == 0) {
      const double sx = rng.uniform(0.08, 0.3), sy = rng.uniform(0.06, 0.2), sz = rng.uniform(0.06, 0.25);
      pose = Eigen::Translation3d(0, 0, sz / 2) * Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ());
      shape = sim::Shape::box(sx, sy, sz, pose);
    } else if (kind == 1) {
      const double r = rng.uniform(0.025, 0.08), h = rng.uniform(0.1, 0.25);
      pose = Eigen::Translation3d(0, 0, r) * Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()) *
             Eigen::AngleAxisd(1.5707963, Eigen::Vector3d::UnitX());  // lying: the side faces the camera
      shape = sim::Shape::cylinder(r, h, false, pose);
    } else {
      const double r = rng.uniform(0.025, 0.12);
      pose = Eigen::Translation3d(0, 0, r) * Eigen::Isometry3d::Identity();
      shape = sim::Shape::sphere(r, pose);
    }
    const double dist = 1.0 + 0.25 * (trial % 3 == 0 ? (trial / 3) % 3 : (trial / 3 + kind) % 3);
    const double el = rng.uniform(0.35, 1.05), az = rng.uniform(0, 6.283);
    const Eigen::Vector3d target = pose.translation();
    const Eigen::Vector3d eye = target + dist * Eigen::Vector3d(std::cos(el) * std::cos(az), std::cos(el) * std::sin(az), std::sin(el));
    const Eigen::Isometry3d T = sim::look_at(eye, target);
    const sim::DepthFrame f = sim::render_depth({sim::table_top(), shape}, sim::PinholeCamera{}, T, sim::KinectNoise{}, rng.next());
    std::vector<Index> obj;
    for (Index i = 0; i < f.points.cols(); ++i)
      if (f.shape_id[static_cast<std::size_t>(i)] == 1) obj.push_back(i);
    Matrix3Xf pts(3, static_cast<Index>(obj.size()));
    for (std::size_t k = 0; k < obj.size(); ++k) pts.col(static_cast<Index>(k)) = f.points.col(obj[k]).cast<float>();
    Descriptor g, p;
    if (describer.describe(make_point_span(pts), settings, g, p) != Status::ok) continue;
    const auto& grid = describer.labeler().grid();
    const auto& L = describer.labeler().labels();
    for (Index v = 0; v < grid.size(); ++v) {
      const auto uv = static_cast<std::size_t>(v);
      if (!std::isfinite(L.k1[uv])) continue;
      const Eigen::Vector3d c = T * grid.centroid(v).cast<double>();
      const Eigen::Vector3d local = shape.T_world_shape.inverse() * c;
      Truth t = other;
      if (kind == 1) {
        t = std::abs(local.z()) < shape.size.y() / 2 - 0.02 ? cylindrical : other;
      } else if (kind == 2) {
        t = spherical;
      } else {
        // Distance to the nearest edge of the box: second-largest |coordinate| deficit.
        Eigen::Vector3d gap = (shape.size / 2 - local.cwiseAbs()).cwiseAbs();
        std::sort(gap.data(), gap.data() + 3);
        const double to_edge = gap(1);
        t = to_edge > 0.025 ? planar : (to_edge < 0.008 ? edge : other);
      }
      if (t == other) continue;
      const double k1 = std::max(L.k1[uv], L.k2[uv]), k2 = std::min(L.k1[uv], L.k2[uv]);
      by_type[t].k1.push_back(k1);
      by_type[t].k2.push_back(k2);
      by_type[t].ratio.push_back(k1 > 0 ? k2 / k1 : 0.0);
    }
  }
  std::printf("| true type | voxels | kappa_1 (1/m): 5 / 50 / 95 %% | kappa_2 (1/m): 5 / 50 / 95 %% | kappa_2 / kappa_1: 5 / 50 / 95 %% |\n");
  std::printf("| --- | --- | --- | --- | --- |\n");
  for (int t = 0; t < 4; ++t) {
    const Samples& s = by_type[t];
    std::printf("| %s | %zu | %.1f / %.1f / %.1f | %.1f / %.1f / %.1f | %.2f / %.2f / %.2f |\n", kTruthName[t], s.k1.size(),
                quantile(s.k1, 0.05), quantile(s.k1, 0.5), quantile(s.k1, 0.95), quantile(s.k2, 0.05), quantile(s.k2, 0.5),
                quantile(s.k2, 0.95), quantile(s.ratio, 0.05), quantile(s.ratio, 0.5), quantile(s.ratio, 0.95));
  }
  return 0;
}
