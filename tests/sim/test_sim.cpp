// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: 2026 surfgrasp contributors
#include "support/catch.hpp"

#include <algorithm>
#include <cmath>
#include <vector>

#include "support/surfaces.hpp"
#include "surfgrasp/sim/kinect.hpp"
#include "surfgrasp/sim/scenes.hpp"

using namespace surfgrasp;
using namespace surfgrasp::sim;
using test::pose;

TEST_CASE("the random generator's stream is xoshiro256** seeded by SplitMix64, on every platform", "[sim]") {
  // Known answers, from an independent implementation of the published algorithms (Python's
  // integers): the same 64-bit words and uniforms on every platform and standard library.
  Rng a(42);
  CHECK(a.next() == 0x15780b2e0c2ec716ull);
  CHECK(a.next() == 0x6104d9866d113a7eull);
  CHECK(a.next() == 0xae17533239e499a1ull);
  Rng u(7);
  CHECK(u.uniform() == 0.7005764821796896);
  // Box-Muller's pair from the next two uniforms (libm's last bit aside).
  Rng g(7);
  CHECK(g.gaussian() == Approx(-0.15157274547711355).margin(1e-15));
  CHECK(g.gaussian() == Approx(0.829897087969257).margin(1e-15));
}

TEST_CASE("the random generator is seeded and its Gaussian has unit variance", "[sim]") {
  Rng a(42), b(42), c(43);
  for (int i = 0; i < 10; ++i) {
    const auto x = a.next();
    CHECK(x == b.next());
    CHECK(x != c.next());
  }
  Rng g(7);
  double sum = 0, sum2 = 0;
  const int n = 200000;
  for (int i = 0; i < n; ++i) {
    const double x = g.gaussian();
    sum += x;
    sum2 += x * x;
  }
  CHECK(std::abs(sum / n) < 0.01);            // 5 sigma of the mean is 0.011
  CHECK(sum2 / n == Approx(1.0).epsilon(0.01));
  for (int i = 0; i < 1000; ++i) {
    const double u = g.uniform();
    CHECK(u >= 0.0);
    CHECK(u < 1.0);
  }
}

TEST_CASE("surface samples lie on their surfaces, with their normals", "[sim]") {
  Rng rng(1);
  const auto T = pose(0.5, {1, 2, 0}, {0.1, 0.2, 0.3});
  const Eigen::Isometry3d Ti = T.inverse();
  for (const Shape& s : {Shape::sphere(0.05, T), Shape::cylinder(0.03, 0.1, true, T),
                         Shape::box(0.1, 0.2, 0.05, T), Shape::plane(0.2, 0.1, T)}) {
    const SurfaceSample smp = sample_surface(s, 2000, 0.0, rng);
    for (Index i = 0; i < 2000; ++i) {
      const Eigen::Vector3d p = Ti * smp.points.col(i);
      const Eigen::Vector3d n = Ti.linear() * smp.normals.col(i);
      CHECK(n.norm() == Approx(1.0));
      // The ray from just outside along -n hits the surface at the point.
      double t;
      Eigen::Vector3d hit_n;
      const Eigen::Vector3d from = smp.points.col(i) + 1e-3 * smp.normals.col(i);
      REQUIRE(intersect(s, from, -smp.normals.col(i), 0.0, t, hit_n));
      CHECK(t == Approx(1e-3).margin(1e-9));
      CHECK(hit_n.dot(smp.normals.col(i)) == Approx(1.0));
      if (s.type == ShapeType::sphere) CHECK(p.norm() == Approx(0.05));
    }
  }
  // Sampling is uniform by area: a box's faces get points in proportion to their areas.
  const SurfaceSample box = sample_surface(Shape::box(0.1, 0.2, 0.4), 60000, 0.0, rng);
  Index top = 0;
  for (Index i = 0; i < box.points.cols(); ++i) top += box.normals(2, i) > 0.5 ? 1 : 0;
  const double expected = 60000.0 * (0.1 * 0.2) / (2 * (0.02 + 0.04 + 0.08));
  CHECK(std::abs(top - expected) < 5 * std::sqrt(expected));
}

TEST_CASE("the simulated Kinect sees a sphere where it is, with the noise model's spread",
          "[sim]") {
  const Shape sphere = Shape::sphere(0.1, pose(0, {0, 0, 1}, {0, 0, 1.0}));
  const Shape wall = Shape::plane(4, 4, pose(0, {0, 0, 1}, {0, 0, 2.0}));
  PinholeCamera cam;
  KinectNoise clean;
  clean.axial = clean.quantize = false;
  const DepthFrame f = render_depth({sphere, wall}, cam, Eigen::Isometry3d::Identity(), clean, 1);
  REQUIRE(f.width == 640);
  REQUIRE(f.points.cols() == 640 * 480);
  // The centre pixel sees the sphere's front at z = 0.9; noise off: exact.
  const Index centre = 240 * 640 + 320;
  CHECK(f.shape_id[centre] == 0);
  // Half a pixel off the axis: 0.86 mm sideways on a 10 cm sphere changes the depth by 4 um.
  CHECK(f.points(2, centre) == Approx(0.9).margin(1e-5));
  Index sphere_px = 0;
  for (Index i = 0; i < f.points.cols(); ++i) {
    if (f.shape_id[i] != 0) continue;
    ++sphere_px;
    CHECK((f.points.col(i) - Eigen::Vector3d(0, 0, 1.0)).norm() == Approx(0.1).epsilon(1e-6));
  }
  // Apparent disc radius ~ f r / sqrt(d^2 - r^2) = 52.8 px: ~8760 pixels.
  CHECK(sphere_px == Approx(constants::pi<double> * 52.8 * 52.8).epsilon(0.03));

  // With noise: the wall at 2 m is flat; its depths scatter by sigma_z(2) = 6.06 mm and land
  // on disparity steps.
  KinectNoise noisy;
  noisy.quantize = false;
  const DepthFrame g = render_depth({wall}, cam, Eigen::Isometry3d::Identity(), noisy, 5);
  double s2 = 0;
  Index n = 0;
  for (Index i = 0; i < g.points.cols(); i += 7) {
    if (!std::isfinite(g.points(2, i))) continue;
    const double e = g.points(2, i) - 2.0;
    s2 += e * e;
    ++n;
  }
  CHECK(std::sqrt(s2 / n) == Approx(0.006064).epsilon(0.05));  // the paper's number, not the function's
  KinectNoise quant;
  quant.axial = false;
  const DepthFrame h = render_depth({wall}, cam, Eigen::Isometry3d::Identity(), quant, 5);
  const double disparity = cam.fx * quant.baseline / h.points(2, centre);
  CHECK(std::abs(disparity * 8 - std::round(disparity * 8)) < 1e-6);
  // Same seed, same frame.
  const DepthFrame g2 = render_depth({wall}, cam, Eigen::Isometry3d::Identity(), noisy, 5);
  CHECK(g2.points.col(1000).isApprox(g.points.col(1000)));
}

TEST_CASE("the Kinect's axial noise is Nguyen, Izadi & Lovell's (2012) model", "[sim]") {
  // sigma_z(z, theta) = 0.0012 + 0.0019 (z - 0.4)^2 + 0.0001 / sqrt(z) * theta^2 / (pi/2 - theta)^2
  // (m), the paper's fit, evaluated by hand.
  const double pi = constants::pi<double>;
  CHECK(kinect_axial_sigma(0.4, 0.0) == Approx(0.0012).margin(1e-12));    // the constant alone
  CHECK(kinect_axial_sigma(1.0, 0.0) == Approx(0.001884).margin(1e-12));  // 1.2 + 1.9 * 0.36 mm
  CHECK(kinect_axial_sigma(2.0, 0.0) == Approx(0.006064).margin(1e-12));  // 1.2 + 1.9 * 2.56 mm
  CHECK(kinect_axial_sigma(1.0, pi / 4) == Approx(0.001984).margin(1e-12));  // + 0.1 mm * 1^2
  CHECK(kinect_axial_sigma(4.0, pi / 3) == Approx(0.026024).margin(1e-12));  // + 0.1 mm / 2 * 2^2
  // Grazing incidence grows without bound; at or past 90 degrees the angle term is left out.
  CHECK(kinect_axial_sigma(1.0, 1.55) > 0.3);  // 0.1 mm * (1.55 / 0.0208)^2 = 0.56 m
  CHECK(kinect_axial_sigma(1.0, pi / 2) == Approx(0.001884).margin(1e-12));
}

TEST_CASE("look_at builds a camera frame: z forward, y down", "[sim]") {
  const Eigen::Isometry3d T = look_at({1, 0, 1}, {0, 0, 0});
  const Eigen::Vector3d fwd = T.linear().col(2);
  CHECK(fwd.isApprox(Eigen::Vector3d(-1, 0, -1).normalized()));
  CHECK(T.linear().col(1).z() < 0);  // image down points down in the world
  CHECK(T.linear().determinant() == Approx(1.0));
}

namespace {
// A 20 x 20 x 10 cm box whose front face is 0.95 m in front of the camera, before a wall at 1.5 m.
std::vector<Shape> box_before_wall() {
  return {Shape::box(0.2, 0.2, 0.1, pose(0, {0, 0, 1}, {0, 0, 1.0})), Shape::plane(4, 4, pose(0, {0, 0, 1}, {0, 0, 1.5}))};
}
KinectNoise exact_depth() {
  KinectNoise n;
  n.axial = n.quantize = false;
  return n;
}
// The box before the wall with exact depths, and with one artefact switched on (same seed).
struct BoxFrames {
  DepthFrame clean, with;
};
BoxFrames render_box(bool KinectNoise::*artefact, std::uint64_t seed) {
  KinectNoise n = exact_depth();
  BoxFrames out;
  out.clean = render_depth(box_before_wall(), PinholeCamera{}, Eigen::Isometry3d::Identity(), n, seed);
  n.*artefact = true;
  out.with = render_depth(box_before_wall(), PinholeCamera{}, Eigen::Isometry3d::Identity(), n, seed);
  return out;
}
}  // namespace

TEST_CASE("sensor artefacts: the projector's shadow is a band beside the object, away from the projector", "[sim][artefacts]") {
  const PinholeCamera cam;
  const BoxFrames frames = render_box(&KinectNoise::projector_shadows, 3);  // the projector 7.5 cm along +x
  const DepthFrame &clean = frames.clean, &shadow = frames.with;
  // On the centre row: the camera sees the wall left of the box below u = cx - 525 * 0.1 / 0.95,
  // and the projector cannot light it down to u = cx - 525 * 0.2013 / 1.5: f b (1/0.95 - 1/1.5) =
  // 15.2 px. Right of the box the projector sees all the camera sees.
  const Index v = 240;
  Index left = 0, right = 0, lost_elsewhere = 0;
  for (Index u = 0; u < cam.width; ++u) {
    const Index i = v * cam.width + u;
    const bool lost = std::isfinite(clean.points(2, i)) && !std::isfinite(shadow.points(2, i));
    if (!lost) continue;
    if (u < 320) ++left;
    else ++right;
    const double x = clean.points(0, i) / clean.points(2, i) * 1.5;  // on the wall
    if (clean.shape_id[std::size_t(i)] != 1 || x < -0.2014 || x > -0.1578) ++lost_elsewhere;
  }
  CHECK(std::abs(left - 15.2) <= 1.0);
  CHECK(right == 0);
  CHECK(lost_elsewhere == 0);
  // Nothing else moves: the pixels both frames see are the same.
  Index differ = 0;
  for (Index i = 0; i < clean.points.cols(); ++i)
    if (std::isfinite(shadow.points(2, i))) differ += clean.points.col(i) != shadow.points.col(i);
  CHECK(differ == 0);
}

TEST_CASE("sensor artefacts: grazing returns drop out between 65 and 75 degrees", "[sim][artefacts]") {
  const PinholeCamera cam;
  const Shape ball = Shape::sphere(0.2, pose(0, {0, 0, 1}, {0, 0, 1.2}));
  KinectNoise n = exact_depth();
  const DepthFrame clean = render_depth({ball}, cam, Eigen::Isometry3d::Identity(), n, 4);
  n.grazing_dropout = true;
  const DepthFrame dropped = render_depth({ball}, cam, Eigen::Isometry3d::Identity(), n, 4);
  Index below = 0, below_kept = 0, above = 0, above_kept = 0, middle = 0, middle_kept = 0;
  for (Index i = 0; i < clean.points.cols(); ++i) {
    if (!std::isfinite(clean.points(2, i))) continue;
    const Eigen::Vector3d p = clean.points.col(i);
    const double theta = std::acos(std::abs((p - Eigen::Vector3d(0, 0, 1.2)).normalized().dot(p.normalized())));
    const bool kept = std::isfinite(dropped.points(2, i));
    if (theta < 1.13) {
      ++below;
      below_kept += kept;
    } else if (theta > 1.31) {
      ++above;
      above_kept += kept;
    } else if (std::abs(theta - 1.2215) < 0.03) {  // 70 deg: half
      ++middle;
      middle_kept += kept;
    }
  }
  CHECK(below_kept == below);
  CHECK(above > 100);
  CHECK(above_kept == 0);
  REQUIRE(middle > 200);
  CHECK(std::abs(double(middle_kept) / middle - 0.5) < 0.1);
}

TEST_CASE("sensor artefacts: dark surfaces lose their returns as the signal falls", "[sim][artefacts]") {
  // The model's own numbers: s = albedo (1 - specular) cos(theta) (2 m / z)^2, lost below 0.15,
  // all lost below 0.05.
  const KinectNoise n0;
  SurfaceMaterial white, grey{0.1, 0.0}, black{0.02, 0.0}, shiny{0.2, 0.5};
  CHECK(kinect_dark_loss(white, 2.0, 0.0, n0) == 0.0);
  CHECK(kinect_dark_loss(grey, 2.0, 0.0, n0) == Approx(0.5));          // s = 0.1
  CHECK(kinect_dark_loss(grey, 1.0, 0.0, n0) == 0.0);                  // s = 0.4
  CHECK(kinect_dark_loss(grey, 1.0, std::acos(0.25), n0) == Approx(0.5));  // s = 0.1 again
  CHECK(kinect_dark_loss(black, 1.0, 0.0, n0) == Approx(0.7));        // s = 0.08
  CHECK(kinect_dark_loss(black, 1.5, 0.0, n0) == 1.0);                // s = 0.036
  CHECK(kinect_dark_loss(shiny, 2.0, 0.0, n0) == Approx(0.5));         // half the light mirrored away
  CHECK(kinect_dark_loss(white, 4.0, 1.3, n0) == 1.0);                 // far and grazing: s = 0.047

  // A wall 1.5 m ahead: each pixel is lost with its own probability, and only then.
  const PinholeCamera cam;
  for (const double albedo : {0.7, 0.06, 0.02}) {
    Shape wall = Shape::plane(4, 4, pose(0, {0, 0, 1}, {0, 0, 1.5}));
    wall.material.ir_albedo = albedo;
    KinectNoise n = exact_depth();
    const DepthFrame clean = render_depth({wall}, cam, Eigen::Isometry3d::Identity(), n, 8);
    n.dark_dropout = true;
    const DepthFrame dark = render_depth({wall}, cam, Eigen::Isometry3d::Identity(), n, 8);
    double expected = 0.0;
    Index seen = 0, lost = 0, moved = 0;
    for (Index i = 0; i < clean.points.cols(); ++i) {
      if (!std::isfinite(clean.points(2, i))) continue;
      ++seen;
      const Eigen::Vector3d p = clean.points.col(i);
      expected += kinect_dark_loss(wall.material, p.z(), std::acos(p.normalized().z()), n);
      if (!std::isfinite(dark.points(2, i))) ++lost;
      else moved += dark.points.col(i) != clean.points.col(i);
    }
    INFO("albedo " << albedo);
    REQUIRE(seen == cam.width * cam.height);
    CHECK(moved == 0);
    CHECK(std::abs(double(lost) - expected) <= 0.01 * seen);
    if (albedo == 0.7) CHECK(lost == 0);
    if (albedo == 0.02) CHECK(lost == seen);
    if (albedo == 0.06) CHECK((lost > seen / 4 && lost < 3 * seen / 4));
  }
}

TEST_CASE("sensor artefacts: a shiny surface loses its mirror highlight, and nothing else", "[sim][artefacts]") {
  const PinholeCamera cam;
  const Eigen::Vector3d centre(0, 0, 1.2), camera = Eigen::Vector3d::Zero(), projector(0.075, 0, 0);
  for (const double specular : {0.0, 0.5, 1.0}) {
    Shape ball = Shape::sphere(0.2, pose(0, {0, 0, 1}, centre));
    ball.material.specular = specular;
    ball.material.ir_albedo = 1.0;  // bright enough that the dark dropout, were it on, would not matter
    KinectNoise n = exact_depth();
    const DepthFrame clean = render_depth({ball}, cam, Eigen::Isometry3d::Identity(), n, 9);
    n.specular_dropout = true;
    const DepthFrame shiny = render_depth({ball}, cam, Eigen::Isometry3d::Identity(), n, 9);
    Index highlight = 0, highlight_lost = 0, elsewhere_lost = 0;
    for (Index i = 0; i < clean.points.cols(); ++i) {
      if (!std::isfinite(clean.points(2, i))) continue;
      const Eigen::Vector3d p = clean.points.col(i);
      const Eigen::Vector3d normal = (p - centre).normalized();
      const Eigen::Vector3d half = ((camera - p).normalized() + (projector - p).normalized()).normalized();
      const bool in = std::acos(std::min(1.0, normal.dot(half))) <= n.specular_lobe;
      const bool lost = !std::isfinite(shiny.points(2, i));
      highlight += in;
      highlight_lost += in && lost;
      elsewhere_lost += !in && lost;
    }
    INFO("specular " << specular);
    // A point d off the ball's front (1 m away) turns its normal by d / 0.2 m and its view of the
    // camera by d / 1 m the other way: the lobe is a disc of d = 0.1 / 6 m, about
    // pi (525 d)^2 = 240 px.
    CHECK(highlight > 200);
    CHECK(highlight < 290);
    CHECK(elsewhere_lost == 0);
    CHECK(std::abs(double(highlight_lost) / highlight - specular) < 0.1);
  }
}

TEST_CASE("sensor artefacts: flying pixels mix the two depths at an edge, and only there", "[sim][artefacts]") {
  const BoxFrames frames = render_box(&KinectNoise::flying_pixels, 5);
  const DepthFrame &clean = frames.clean, &fly = frames.with;
  Index flying = 0, elsewhere = 0, off_ray = 0;
  for (Index i = 0; i < clean.points.cols(); ++i) {
    if (!std::isfinite(clean.points(2, i))) continue;
    REQUIRE(std::isfinite(fly.points(2, i)));  // nothing is lost
    if (fly.points(2, i) == clean.points(2, i)) continue;
    ++flying;
    const double z = fly.points(2, i);
    // On the box's silhouette, between its front (0.95 m) and the wall (1.5 m), on its own ray.
    if (clean.shape_id[std::size_t(i)] != 0 || !(z > 0.95 && z < 1.5)) ++elsewhere;
    off_ray += (fly.points.col(i) / z - clean.points.col(i) / clean.points(2, i)).norm() > 1e-12;
  }
  // The silhouette's near-side pixels: about 4 x 110 px, half of them mixed.
  CHECK(flying > 150);
  CHECK(flying < 300);
  CHECK(elsewhere == 0);
  CHECK(off_ray == 0);
}

TEST_CASE("sensor artefacts: lateral edge noise makes the silhouette ragged by about a pixel", "[sim][artefacts]") {
  const PinholeCamera cam;
  const BoxFrames frames = render_box(&KinectNoise::lateral_edge_noise, 6);
  const DepthFrame &clean = frames.clean, &ragged = frames.with;
  Index changed = 0, far_from_edge = 0, foreign = 0;
  for (Index v = 0; v < cam.height; ++v)
    for (Index u = 0; u < cam.width; ++u) {
      const Index i = v * cam.width + u;
      if (clean.shape_id[std::size_t(i)] == ragged.shape_id[std::size_t(i)]) continue;
      ++changed;
      // Within a pixel of the silhouette in the clean frame.
      bool edge = false;
      for (Index y = std::max<Index>(0, v - 1); y <= std::min<Index>(cam.height - 1, v + 1); ++y)
        for (Index x = std::max<Index>(0, u - 1); x <= std::min<Index>(cam.width - 1, u + 1); ++x)
          edge = edge || clean.shape_id[std::size_t(y * cam.width + x)] != clean.shape_id[std::size_t(i)];
      far_from_edge += !edge;
      // The depth now is one the sensor measured within 4 px (4 sigma), or no return from there.
      const double z = ragged.points(2, i);
      bool found = false;
      for (Index y = std::max<Index>(0, v - 4); y <= std::min<Index>(cam.height - 1, v + 4) && !found; ++y)
        for (Index x = std::max<Index>(0, u - 4); x <= std::min<Index>(cam.width - 1, u + 4) && !found; ++x) {
          const double c = clean.points(2, y * cam.width + x);
          found = std::isnan(z) ? std::isnan(c) : c == z;
        }
      foreign += !found;
    }
  CHECK(changed > 100);
  CHECK(far_from_edge == 0);
  CHECK(foreign == 0);
}

TEST_CASE("sensor artefacts: seeded, off by default, and independent of one another", "[sim][artefacts]") {
  const PinholeCamera cam;
  const KinectNoise plain;
  CHECK_FALSE(plain.projector_shadows);
  CHECK_FALSE(plain.grazing_dropout);
  CHECK_FALSE(plain.flying_pixels);
  CHECK_FALSE(plain.lateral_edge_noise);
  CHECK_FALSE(plain.dark_dropout);
  CHECK_FALSE(plain.specular_dropout);
  const KinectNoise all = KinectNoise::with_artefacts();
  const DepthFrame a = render_depth(box_before_wall(), cam, Eigen::Isometry3d::Identity(), all, 7);
  const DepthFrame b = render_depth(box_before_wall(), cam, Eigen::Isometry3d::Identity(), all, 7);
  Index same = 0;
  for (Index i = 0; i < a.points.cols(); ++i)
    same += (std::isnan(a.points(2, i)) && std::isnan(b.points(2, i))) || a.points.col(i) == b.points.col(i);
  CHECK(same == a.points.cols());
  // The axial noise is drawn the same with the dropouts on: a kept pixel is unchanged. A dark,
  // shiny box, so that each dropout loses some of the frame.
  std::vector<Shape> shapes = box_before_wall();
  shapes[0].material = SurfaceMaterial{0.03, 0.8};
  KinectNoise dropout = plain;
  dropout.grazing_dropout = dropout.dark_dropout = dropout.specular_dropout = true;
  const DepthFrame p = render_depth(shapes, cam, Eigen::Isometry3d::Identity(), plain, 7);
  const DepthFrame d = render_depth(shapes, cam, Eigen::Isometry3d::Identity(), dropout, 7);
  Index differ = 0, lost = 0;
  for (Index i = 0; i < p.points.cols(); ++i) {
    if (std::isfinite(d.points(2, i))) differ += p.points.col(i) != d.points.col(i);
    else lost += std::isfinite(p.points(2, i));
  }
  CHECK(differ == 0);
  CHECK(lost > 1000);
}

TEST_CASE("table-top scenes: varied materials change the objects' materials and nothing else", "[sim][artefacts]") {
  TableSceneParams plain;
  plain.noise = KinectNoise::with_artefacts();
  plain.noise.dark_dropout = plain.noise.specular_dropout = false;
  // A quarter of the pixels (the property does not depend on them; under qemu and the sanitizers
  // the full frames took 90 s).
  plain.camera.width = 320;
  plain.camera.height = 240;
  plain.camera.fx = plain.camera.fy = 262.5;
  plain.camera.cx = 159.5;
  plain.camera.cy = 119.5;
  TableSceneParams varied = plain;
  varied.varied_materials = true;
  int objects = 0, dark = 0, shiny = 0;
  for (std::uint64_t seed = 1; seed <= 6; ++seed) {
    TableScene a, b;
    REQUIRE(make_table_scene(seed, plain, a) == Status::ok);
    REQUIRE(make_table_scene(seed, varied, b) == Status::ok);
    REQUIRE(a.shapes.size() == b.shapes.size());
    CHECK(a.T_world_camera.isApprox(b.T_world_camera, 0.0));
    // Without the material dropouts the frames are the same.
    Index differ = 0;
    for (Index i = 0; i < a.frame.points.cols(); ++i)
      differ += !(a.frame.points.col(i) == b.frame.points.col(i) ||
                  (std::isnan(a.frame.points(2, i)) && std::isnan(b.frame.points(2, i))));
    CHECK(differ == 0);
    for (std::size_t i = 0; i < a.shapes.size(); ++i) {
      CHECK(a.shapes[i].material.ir_albedo == SurfaceMaterial{}.ir_albedo);
      CHECK(a.shapes[i].T_world_shape.isApprox(b.shapes[i].T_world_shape, 0.0));
    }
    for (const ObjectTruth& t : b.objects) {
      const SurfaceMaterial& m = b.shapes[static_cast<std::size_t>(t.shape)].material;
      CHECK((m.ir_albedo >= 0.02 && m.ir_albedo <= 0.9));
      CHECK((m.specular == 0.0 || (m.specular >= 0.3 && m.specular <= 0.9)));
      ++objects;
      dark += m.ir_albedo < 0.1;
      shiny += m.specular > 0.0;
    }
  }
  // Log-uniform albedo: P(< 0.1) = ln 5 / ln 45 = 0.42; one in four shiny.
  CHECK(dark > objects / 6);
  CHECK(shiny > 0);
  CHECK(shiny < objects / 2 + 2);
}

TEST_CASE("table-top scenes: pixels are matched to the object most of them see", "[sim]") {
  TableScene scene;
  REQUIRE(make_table_scene(3, TableSceneParams{}, scene) == Status::ok);
  const Index table = 0;  // the table top is the first shape
  for (std::size_t k = 0; k < scene.objects.size(); ++k) {
    std::vector<Index> mine, table_px;
    for (std::size_t i = 0; i < scene.frame.shape_id.size(); ++i) {
      if (scene.frame.shape_id[i] == scene.objects[k].shape) mine.push_back(static_cast<Index>(i));
      if (scene.frame.shape_id[i] == table && table_px.size() < mine.size() / 3) table_px.push_back(static_cast<Index>(i));
    }
    if (mine.empty()) continue;
    const TruthMatch m = match_truth(scene, mine);
    CHECK(m.object == static_cast<Index>(k));
    CHECK(m.votes == static_cast<Index>(mine.size()));
    CHECK(m.runner_up == 0);
    // With some of the table's pixels too, and indices outside the frame: still this object.
    std::vector<Index> mixed = mine;
    mixed.insert(mixed.end(), table_px.begin(), table_px.end());
    mixed.push_back(-1);
    mixed.push_back(scene.frame.width * scene.frame.height);
    const TruthMatch n = match_truth(scene, mixed);
    CHECK(n.object == static_cast<Index>(k));
    CHECK(n.runner_up == static_cast<Index>(table_px.size()));
    // Mostly table: no object.
    CHECK(match_truth(scene, table_px).object == -1);
  }
  CHECK(match_truth(scene, {}).object == -1);
}
