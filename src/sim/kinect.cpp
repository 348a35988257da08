// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: 2026 surfgrasp contributors
#include "surfgrasp/sim/kinect.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

namespace surfgrasp::sim {
namespace {
// Nguyen, Izadi & Lovell (2012), axial noise fit: constant, quadratic-in-depth and
// incidence-angle terms (m).
constexpr double kAxialConst = 0.0012;
constexpr double kAxialQuad = 0.0019;
constexpr double kAxialQuadCentre = 0.4;
constexpr double kAxialAngle = 0.0001;

// The artefacts' own random streams: a stream per artefact, from the frame's seed.
constexpr std::uint64_t kDropoutStream = 0x5A17D809ull, kFlyingStream = 0xF1A7F1A7ull, kLateralStream = 0x1A7E2A1ull,
                        kMaterialStream = 0xDA2C5BECull;

// The nearest shape a ray meets: its index (-1 for none), ray parameter and normal.
struct RayHit {
  Index id = -1;
  double t = std::numeric_limits<double>::infinity();
  Eigen::Vector3d normal = Eigen::Vector3d::Zero();
};

RayHit cast(const std::vector<Shape>& shapes, const Eigen::Vector3d& origin, const Eigen::Vector3d& dir) {
  RayHit hit;
  for (std::size_t s = 0; s < shapes.size(); ++s) {
    double t;
    Eigen::Vector3d nrm;
    if (intersect(shapes[s], origin, dir, 1e-9, t, nrm) && t < hit.t) {
      hit.t = t;
      hit.normal = nrm;
      hit.id = static_cast<Index>(s);
    }
  }
  return hit;
}

// The uniforms a pixel draws for its dropouts, hit or not, each from its artefact's stream.
struct DropoutDraws {
  double grazing = 1.0, dark = 1.0, specular = 1.0;
};

// Whether the segment from the projector to `p` (world) is blocked by a shape before reaching p.
bool shadowed(const std::vector<Shape>& shapes, const Eigen::Vector3d& projector, const Eigen::Vector3d& p) {
  const Eigen::Vector3d d = p - projector;
  const double length = d.norm();
  const Eigen::Vector3d dir = d / length;
  for (const Shape& s : shapes) {
    double t;
    Eigen::Vector3d nrm;
    // 0.1 mm short of the point: its own surface does not shadow it.
    if (intersect(s, projector, dir, 1e-9, t, nrm) && t < length - 1e-4) return true;
  }
  return false;
}

// Whether a shiny surface at `p` (normal n) mirrors the projector into the camera: its normal is
// within the lobe of the half-way vector between the directions to the two.
bool in_highlight(const Eigen::Vector3d& p, const Eigen::Vector3d& n, const Eigen::Vector3d& camera,
                  const Eigen::Vector3d& projector, double lobe) {
  const Eigen::Vector3d half = ((camera - p).normalized() + (projector - p).normalized()).normalized();
  return std::abs(n.dot(half)) >= std::cos(lobe);
}

// A depth image's pixel is on an edge when a 4-neighbour is edge_jump deeper or has no return.
bool near_side_of_edge(const std::vector<double>& depth, Index w, Index h, Index u, Index v, double jump, double& far) {
  const double z = depth[static_cast<std::size_t>(v * w + u)];
  bool edge = false;
  far = z;
  const Index du[4] = {1, -1, 0, 0}, dv[4] = {0, 0, 1, -1};
  for (int k = 0; k < 4; ++k) {
    const Index x = u + du[k], y = v + dv[k];
    if (x < 0 || y < 0 || x >= w || y >= h) continue;
    const double n = depth[static_cast<std::size_t>(y * w + x)];
    if (!std::isfinite(n)) {
      edge = true;
      continue;
    }
    if (n - z > jump) {
      edge = true;
      far = std::max(far, n);
    }
  }
  return edge;
}

bool on_edge(const std::vector<double>& depth, Index w, Index h, Index u, Index v, double jump) {
  for (Index y = std::max<Index>(0, v - 1); y <= std::min(h - 1, v + 1); ++y)
    for (Index x = std::max<Index>(0, u - 1); x <= std::min(w - 1, u + 1); ++x) {
      const double a = depth[static_cast<std::size_t>(v * w + u)], b = depth[static_cast<std::size_t>(y * w + x)];
      if (std::isfinite(a) != std::isfinite(b) || std::abs(a - b) > jump) return true;
    }
  return false;
}

// Flying pixels, then lateral edge noise, on the frame's depths (NaN: no return).
void edge_artefacts(const PinholeCamera& cam, const KinectNoise& noise, std::uint64_t seed, DepthFrame& f) {
  const Index w = cam.width, h = cam.height;
  std::vector<double> depth(static_cast<std::size_t>(w * h));
  for (Index i = 0; i < w * h; ++i) depth[static_cast<std::size_t>(i)] = f.points(2, i);
  const auto ray = [&](Index u, Index v) { return Eigen::Vector3d((u - cam.cx) / cam.fx, (v - cam.cy) / cam.fy, 1.0); };
  if (noise.flying_pixels) {
    Rng rng(seed ^ kFlyingStream);
    std::vector<double> mixed = depth;
    for (Index v = 0; v < h; ++v)
      for (Index u = 0; u < w; ++u) {
        const double pick = rng.uniform(), a = rng.uniform();  // two draws a pixel, always
        const double z = depth[static_cast<std::size_t>(v * w + u)];
        double far = z;
        if (!std::isfinite(z) || !near_side_of_edge(depth, w, h, u, v, noise.edge_jump, far) || far == z) continue;
        if (pick >= noise.flying_fraction) continue;
        mixed[static_cast<std::size_t>(v * w + u)] = z + a * (far - z);
      }
    depth.swap(mixed);
  }
  if (noise.lateral_edge_noise) {
    Rng rng(seed ^ kLateralStream);
    std::vector<double> moved = depth;
    std::vector<Index> moved_id = f.shape_id;
    for (Index v = 0; v < h; ++v)
      for (Index u = 0; u < w; ++u) {
        const double gu = rng.gaussian(), gv = rng.gaussian();  // two draws a pixel, always
        if (!on_edge(depth, w, h, u, v, noise.edge_jump)) continue;
        const Index x = std::clamp<Index>(u + static_cast<Index>(std::lround(noise.lateral_sigma_px * gu)), 0, w - 1);
        const Index y = std::clamp<Index>(v + static_cast<Index>(std::lround(noise.lateral_sigma_px * gv)), 0, h - 1);
        moved[static_cast<std::size_t>(v * w + u)] = depth[static_cast<std::size_t>(y * w + x)];
        moved_id[static_cast<std::size_t>(v * w + u)] = f.shape_id[static_cast<std::size_t>(y * w + x)];
      }
    depth.swap(moved);
    f.shape_id.swap(moved_id);
  }
  for (Index v = 0; v < h; ++v)
    for (Index u = 0; u < w; ++u) {
      const Index i = v * w + u;
      const double z = depth[static_cast<std::size_t>(i)];
      if (std::isfinite(z)) {
        f.points.col(i) = ray(u, v) * z;
      } else {
        f.points.col(i).setConstant(std::numeric_limits<double>::quiet_NaN());
        f.shape_id[static_cast<std::size_t>(i)] = -1;
      }
    }
}

}  // namespace

double kinect_axial_sigma(double z, double theta) {
  const double dz = z - kAxialQuadCentre;
  double sigma = kAxialConst + kAxialQuad * dz * dz;
  const double half_pi = 0.5 * constants::pi<double>;
  if (theta > 0.0 && theta < half_pi) {
    const double g = theta / (half_pi - theta);
    sigma += kAxialAngle / std::sqrt(z) * g * g;
  }
  return sigma;
}

double kinect_dark_loss(const SurfaceMaterial& m, double z, double theta, const KinectNoise& noise) {
  const double zr = noise.signal_reference_depth / z;
  const double signal = m.ir_albedo * (1.0 - m.specular) * std::cos(theta) * zr * zr;
  if (signal >= noise.signal_start) return 0.0;
  if (signal <= noise.signal_end) return 1.0;
  return (noise.signal_start - signal) / (noise.signal_start - noise.signal_end);
}

namespace {

// Whether a return at `depth` and incidence `theta` is lost to the incidence cut-off, the grazing
// dropout or the dark dropout (the specular and shadow tests need the geometry).
bool return_lost(const KinectNoise& noise, const SurfaceMaterial& m, double depth, double theta,
                 const DropoutDraws& draws) {
  if (theta > noise.max_incidence) return true;
  if (noise.grazing_dropout && theta > noise.dropout_start &&
      draws.grazing < (theta - noise.dropout_start) / std::max(1e-12, noise.dropout_end - noise.dropout_start))
    return true;
  return noise.dark_dropout && draws.dark < kinect_dark_loss(m, depth, theta, noise);
}

// The depth the sensor reports for a true `depth`: axial noise, then disparity quantisation
// (NaN when the disparity rounds to zero).
double measured_depth(const PinholeCamera& cam, const KinectNoise& noise, double depth, double theta, double g) {
  double z = depth;
  if (noise.axial) z += kinect_axial_sigma(z, theta) * g;
  if (noise.quantize && z > 0.0) {
    const double disparity = cam.fx * noise.baseline / z;
    const double q = std::round(disparity / noise.disparity_step) * noise.disparity_step;
    if (q <= 0.0) return std::numeric_limits<double>::quiet_NaN();
    z = cam.fx * noise.baseline / q;
  }
  return z;
}

}  // namespace

DepthFrame render_depth(const std::vector<Shape>& shapes, const PinholeCamera& cam,
                        const Eigen::Isometry3d& T_world_camera, const KinectNoise& noise,
                        std::uint64_t seed) {
  DepthFrame f;
  f.width = cam.width;
  f.height = cam.height;
  const Index n = cam.width * cam.height;
  f.points.setConstant(3, n, std::numeric_limits<double>::quiet_NaN());
  f.shape_id.assign(static_cast<std::size_t>(n), -1);
  Rng rng(seed), dropout_rng(seed ^ kDropoutStream), material_rng(seed ^ kMaterialStream);
  const bool material_dropouts = noise.dark_dropout || noise.specular_dropout;
  const Eigen::Vector3d origin = T_world_camera.translation();
  const Eigen::Matrix3d R = T_world_camera.linear();
  const Eigen::Vector3d projector = T_world_camera * Eigen::Vector3d(noise.projector_x, 0.0, 0.0);
  for (Index v = 0; v < cam.height; ++v) {
    for (Index u = 0; u < cam.width; ++u) {
      const Eigen::Vector3d ray_c((u - cam.cx) / cam.fx, (v - cam.cy) / cam.fy, 1.0);
      const Eigen::Vector3d ray_w = R * ray_c;
      const RayHit hit = cast(shapes, origin, ray_w);
      // Draw the noise for every pixel, hit or not, so one pixel's noise does not depend on
      // what the others see.
      const double g = rng.gaussian();
      DropoutDraws draws;
      if (noise.grazing_dropout) draws.grazing = dropout_rng.uniform();
      if (material_dropouts) {
        draws.dark = material_rng.uniform();
        draws.specular = material_rng.uniform();
      }
      if (hit.id < 0) continue;
      const double depth = hit.t;  // ray_c has unit z: the ray parameter is the depth
      const double theta = std::acos(std::min(1.0, std::abs(hit.normal.dot(ray_w.normalized()))));
      const Eigen::Vector3d p = origin + depth * ray_w;
      const SurfaceMaterial& material = shapes[static_cast<std::size_t>(hit.id)].material;
      if (return_lost(noise, material, depth, theta, draws) ||
          (noise.specular_dropout && draws.specular < material.specular &&
           in_highlight(p, hit.normal, origin, projector, noise.specular_lobe)) ||
          (noise.projector_shadows && shadowed(shapes, projector, p)))
        continue;
      const double z = measured_depth(cam, noise, depth, theta, g);
      if (!(z >= noise.min_depth && z <= noise.max_depth)) continue;
      const Index i = v * cam.width + u;
      f.points.col(i) = ray_c * z;
      f.shape_id[static_cast<std::size_t>(i)] = hit.id;
    }
  }
  if (noise.flying_pixels || noise.lateral_edge_noise) edge_artefacts(cam, noise, seed, f);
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
