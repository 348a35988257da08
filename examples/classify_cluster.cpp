// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: 2026 surfgrasp contributors
// Classify one object's points as box, cylinder or sphere, and fit that primitive: the one-call
// helpers of <surfgrasp/helpers.hpp> on a PCD or PLY file of a segmented cluster (in metres, in
// the sensor's frame). Without a file it classifies a simulated Kinect capture of a can.
//
//   build/release/examples/classify_cluster [cluster.pcd] [a,b,c,d: the support plane, n up]

#include <cstdio>
#include <cstdlib>
#include <string>

#include <surfgrasp/helpers.hpp>
#include <surfgrasp/io/cloud.hpp>
#include <surfgrasp/sim/objects.hpp>

using namespace surfgrasp;

int main(int argc, char** argv) {
  Matrix3Xf cluster;
  Plane support;  // the table, in the cluster's frame
  if (argc > 1) {
    io::Cloud cloud;
    if (const io::IoResult r = io::read_cloud(argv[1], cloud); !r) {
      std::fprintf(stderr, "%s\n", r.message.c_str());
      return 1;
    }
    cluster = cloud.xyz<float>();
    if (argc > 2 && std::sscanf(argv[2], "%lf,%lf,%lf,%lf", &support.normal.x(), &support.normal.y(),
                                &support.normal.z(), &support.d) != 4) {
      std::fprintf(stderr, "expected the plane as a,b,c,d, got '%s'\n", argv[2]);
      return 1;
    }
  } else {
    sim::ObjectCapture cap;
    if (sim::capture_object(sim::find_object_family("can"), sim::View{}, 3, sim::CaptureParams{}, cap) != Status::ok) {
      std::fprintf(stderr, "the simulated capture failed\n");
      return 1;
    }
    cluster = cap.cluster;
    // The table (world z = 0) in the camera frame: n = R^T e_z, d = the camera's height.
    const Eigen::Isometry3d& T = cap.T_world_camera;
    support.normal = T.linear().transpose() * Eigen::Vector3d::UnitZ();
    support.d = T.translation().z();
  }
  support.normal.normalize();

  const Classification c = classify_cluster(make_point_span(cluster));  // GRSD, the built-in model
  if (c.status != Status::ok) {
    std::fprintf(stderr, "cannot classify %ld points: %s\n", static_cast<long>(cluster.cols()), to_string(c.status));
    return 1;
  }
  std::printf("%ld points: %s (box %.3f, cylinder %.3f, sphere %.3f)\n", static_cast<long>(cluster.cols()),
              to_string(c.cls), c.scores[0], c.scores[1], c.scores[2]);
  const PrimitiveFit f = fit_primitive(make_point_span(cluster), c.cls, support);
  if (f.status != Status::ok) {
    std::printf("no %s fits: %s\n", to_string(c.cls), to_string(f.status));
    return 0;
  }
  switch (f.cls) {
    case PrimitiveClass::sphere:
      std::printf("sphere: radius %.1f mm\n", 1000.0 * f.sphere.radius);
      break;
    case PrimitiveClass::cylinder:
      std::printf("cylinder: radius %.1f mm, height %.1f mm\n", 1000.0 * f.cylinder.radius, 1000.0 * f.cylinder.height);
      break;
    case PrimitiveClass::box:
      std::printf("box: %.1f x %.1f x %.1f mm\n", 1000.0 * f.box.extents.x(), 1000.0 * f.box.extents.y(),
                  1000.0 * f.box.extents.z());
      break;
  }
  std::printf("%ld inliers, rms %.2f mm\n", static_cast<long>(f.inliers), 1000.0 * f.rms);
  return 0;
}
