// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: 2026 surfgrasp contributors
#include "surfgrasp/sim/kinect.hpp"

#include <cmath>
#include <limits>

namespace surfgrasp::sim {
namespace {
constexpr double kHalfPi = 1.5707963267948966192313216916398;
// Nguyen, Izadi & Lovell (2012), axial noise fit: constant, quadratic-in-depth and
// incidence-angle terms (m).
constexpr double kAxialConst = 0.0012;
constexpr double kAxialQuad = 0.0019;
constexpr double kAxialQuadCentre = 0.4;
constexpr double kAxialAngle = 0.0001;
}  // namespace

double kinect_axial_sigma(double z, double theta) {
  const double dz = z - kAxialQuadCentre;
  double sigma = kAxialConst + kAxialQuad * dz * dz;
  if (theta > 0.0 && theta < kHalfPi) {
    const double g = theta / (kHalfPi - theta);
    sigma += kAxialAngle / std::sqrt(z) * g * g;
  }
  return sigma;
}

DepthFrame render_depth(const std::vector<Shape>& shapes, const PinholeCamera& cam,
                        const Eigen::Isometry3d& T_world_camera, const KinectNoise& noise,
                        std::uint64_t seed) {
  DepthFrame f;
  f.width = cam.width;
  f.height = cam.height;
  const Index n = cam.width * cam.height;
  f.points.setConstant(3, n, std::numeric_limits<double>::quiet_NaN());
  f.shape_id.assign(static_cast<std::size_t>(n), -1);
  Rng rng(seed);
  const Eigen::Vector3d origin = T_world_camera.translation();
  const Eigen::Matrix3d R = T_world_camera.linear();
  for (Index v = 0; v < cam.height; ++v) {
    for (Index u = 0; u < cam.width; ++u) {
      const Eigen::Vector3d ray_c((u - cam.cx) / cam.fx, (v - cam.cy) / cam.fy, 1.0);
      const Eigen::Vector3d ray_w = R * ray_c;
      double best = std::numeric_limits<double>::infinity();
      Eigen::Vector3d best_n = Eigen::Vector3d::Zero();
      Index best_id = -1;
      for (std::size_t s = 0; s < shapes.size(); ++s) {
        double t;
        Eigen::Vector3d nrm;
        if (intersect(shapes[s], origin, ray_w, 1e-9, t, nrm) && t < best) {
          best = t;
          best_n = nrm;
          best_id = static_cast<Index>(s);
        }
      }
      // Draw the noise for every pixel, hit or not, so one pixel's noise does not depend on
      // what the others see.
      const double g = rng.gaussian();
      if (best_id < 0) continue;
      double z = best;  // ray_c has unit z: the ray parameter is the depth
      const double cos_inc = std::abs(best_n.dot(ray_w.normalized()));
      const double theta = std::acos(std::min(1.0, cos_inc));
      if (theta > noise.max_incidence) continue;
      if (noise.axial) z += kinect_axial_sigma(z, theta) * g;
      if (noise.quantize && z > 0.0) {
        const double disparity = cam.fx * noise.baseline / z;
        const double q = std::round(disparity / noise.disparity_step) * noise.disparity_step;
        if (q <= 0.0) continue;
        z = cam.fx * noise.baseline / q;
      }
      if (z < noise.min_depth || z > noise.max_depth) continue;
      const Index i = v * cam.width + u;
      f.points.col(i) = ray_c * z;
      f.shape_id[static_cast<std::size_t>(i)] = best_id;
    }
  }
  return f;
}

Eigen::Isometry3d look_at(const Eigen::Vector3d& eye, const Eigen::Vector3d& target,
                          const Eigen::Vector3d& up) {
  const Eigen::Vector3d z = (target - eye).normalized();
  Eigen::Vector3d x = z.cross(up);  // camera x (right) = forward x up, with y pointing down
  if (x.squaredNorm() < 1e-12) x = z.unitOrthogonal();
  x.normalize();
  const Eigen::Vector3d y = z.cross(x);
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear().col(0) = x;
  T.linear().col(1) = y;
  T.linear().col(2) = z;
  T.translation() = eye;
  return T;
}

}  // namespace surfgrasp::sim
