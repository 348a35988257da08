// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: 2026 surfgrasp contributors
// The built-in frame: a table top with a box, a can and a ball seen by a simulated Kinect v1
// from 1.1 m, looking down at 40 degrees.

#include "commands.hpp"
#include "surfgrasp/sim/kinect.hpp"

namespace surfgrasp::cli {

io::Cloud demo_cloud() {
  using sim::Shape;
  const auto at = [](double x, double y, double z) {
    Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
    T.translation() = Eigen::Vector3d(x, y, z);
    return T;
  };
  // World: z up, table top at z = 0.
  std::vector<Shape> shapes = {
      Shape::box(1.2, 0.8, 0.04, at(0, 0, -0.02)),      // table top
      Shape::plane(6, 6, at(0, 0, -0.75)),              // floor
      Shape::box(0.16, 0.06, 0.22, at(-0.15, 0.05, 0.11)),  // carton
      Shape::cylinder(0.033, 0.12, true, at(0.05, 0.0, 0.06)),  // can
      Shape::sphere(0.045, at(0.22, 0.08, 0.045)),      // ball
  };
  const Eigen::Vector3d eye(0.0, -0.85, 0.7);
  const Eigen::Isometry3d T_world_camera = sim::look_at(eye, Eigen::Vector3d(0.03, 0.0, 0.05));
  const sim::DepthFrame f =
      sim::render_depth(shapes, sim::PinholeCamera{}, T_world_camera, sim::KinectNoise{}, 2026);
  const Matrix3Xf pts = f.points.cast<float>();
  return io::make_cloud<float>(make_point_span(pts), static_cast<std::uint32_t>(f.width),
                               static_cast<std::uint32_t>(f.height));
}

}  // namespace surfgrasp::cli
