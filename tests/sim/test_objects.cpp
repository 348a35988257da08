// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: 2026 surfgrasp contributors
// Implicit shapes (distance functions, ray casting) against closed forms, and the household
// object captures.

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <map>
#include <string>

#include "support/catch.hpp"
#include "support/shared_data.hpp"
#include "surfgrasp/sim/dataset.hpp"
#include "surfgrasp/sim/scenes.hpp"

using namespace surfgrasp;
using namespace surfgrasp::sim;

TEST_CASE("implicit shapes: distances against closed forms", "[sim][implicit]") {
  Rng rng(3);
  const Shape box = Shape::box(0.2, 0.1, 0.06);
  const Shape sharp = Shape::rounded_box(0.2, 0.1, 0.06, 0.0);
  const Shape rounded = Shape::rounded_box(0.2, 0.1, 0.06, 0.01);
  const Shape sphere = Shape::sphere(0.05);
  const Shape ell = Shape::ellipsoid(0.05, 0.05, 0.05);
  const Shape cyl = Shape::cylinder(0.04, 0.12, true);
  const Shape rev = Shape::revolved({{0, -0.06}, {0.04, -0.06}, {0.04, 0.06}, {0, 0.06}});
  for (int i = 0; i < 2000; ++i) {
    const Eigen::Vector3d p(rng.uniform(-0.2, 0.2), rng.uniform(-0.2, 0.2), rng.uniform(-0.2, 0.2));
    CHECK(signed_distance(sharp, p) == Approx(signed_distance(box, p)).margin(1e-12));
    CHECK(signed_distance(ell, p) == Approx(signed_distance(sphere, p)).margin(1e-12));
    CHECK(signed_distance(rev, p) == Approx(signed_distance(cyl, p)).margin(1e-12));
    // Rounding removes material: never closer to the outside than the sharp box, at most r more.
    CHECK(signed_distance(rounded, p) >= signed_distance(box, p) - 1e-12);
    CHECK(signed_distance(rounded, p) <= signed_distance(box, p) + 0.01 * (std::sqrt(3.0) - 1) + 1e-12);
  }
  // An elongated ellipsoid: the bound never exceeds the true distance (checked along the axes).
  const Shape lemon = Shape::ellipsoid(0.06, 0.03, 0.03);
  CHECK(signed_distance(lemon, Eigen::Vector3d(0.1, 0, 0)) <= 0.04 + 1e-12);
  CHECK(signed_distance(lemon, Eigen::Vector3d(0, 0.1, 0)) == Approx(0.07));
  CHECK(signed_distance(lemon, Eigen::Vector3d::Zero()) < 0.0);
}

TEST_CASE("implicit shapes: ray casting agrees with the analytic shapes", "[sim][implicit]") {
  const Eigen::Isometry3d pose = Eigen::Translation3d(0.02, -0.01, 1.0) * Eigen::AngleAxisd(0.7, Eigen::Vector3d(1, 1, 0).normalized());
  const Shape pairs[][2] = {
      {Shape::sphere(0.05, pose), Shape::ellipsoid(0.05, 0.05, 0.05, pose)},
      {Shape::box(0.2, 0.1, 0.06, pose), Shape::rounded_box(0.2, 0.1, 0.06, 0.0, pose)},
      {Shape::cylinder(0.04, 0.12, true, pose), Shape::revolved({{0, -0.06}, {0.04, -0.06}, {0.04, 0.06}, {0, 0.06}}, pose)},
  };
  Rng rng(9);
  for (const auto& pr : pairs) {
    int hits = 0;
    for (int i = 0; i < 3000; ++i) {
      const Eigen::Vector3d dir = Eigen::Vector3d(rng.uniform(-0.12, 0.12), rng.uniform(-0.12, 0.12), 1.0).normalized();
      double ta = 0, tb = 0;
      Eigen::Vector3d na, nb;
      const bool a = intersect(pr[0], Eigen::Vector3d::Zero(), dir, 1e-9, ta, na);
      const bool b = intersect(pr[1], Eigen::Vector3d::Zero(), dir, 1e-9, tb, nb);
      if (a != b) {
        // Only a ray grazing an edge may disagree: it passes within 1e-5 of the surface.
        const double d = std::abs(signed_distance(pr[0], (a ? ta : tb) * dir));
        CHECK(d < 1e-4);
        continue;
      }
      if (!a) continue;
      ++hits;
      CHECK(tb == Approx(ta).margin(2e-6));
      CHECK(na.dot(nb) > 0.999);
    }
    CHECK(hits > 300);
  }
}

TEST_CASE("round_profile: fillets stay inside the polygon and are tangent", "[sim][implicit]") {
  const std::vector<Eigen::Vector2d> can = {{0, 0}, {0.04, 0}, {0.04, 0.12}, {0, 0.12}};
  const auto r = round_profile(can, 0.005, 6);
  CHECK(r.size() == 2 + 2 * 7);
  for (const auto& v : r) {
    CHECK(v.x() >= -1e-12);
    CHECK(v.x() <= 0.04 + 1e-12);
    CHECK(v.y() >= -1e-12);
    CHECK(v.y() <= 0.12 + 1e-12);
  }
  // The corner (0.04, 0) is cut off by r (1 - 1/sqrt 2) along the diagonal.
  const Shape s = Shape::revolved(r);
  CHECK(signed_distance(s, Eigen::Vector3d(0.04, 0, 0)) == Approx(0.005 * (std::sqrt(2.0) - 1)).margin(2e-4));
}

TEST_CASE("object families: every family captures, at every distance", "[sim][objects]") {
  const auto families = object_families();
  REQUIRE(families.size() >= 12);
  int in_scenes[3] = {}, others[3] = {};
  for (std::size_t f = 0; f < families.size(); ++f) {
    (families[f].in_scenes ? in_scenes : others)[static_cast<int>(families[f].cls)]++;
    CHECK(find_object_family(families[f].name) == static_cast<Index>(f));
    for (const double d : {1.0, 1.5}) {
      View v;
      v.distance = d;
      v.elevation = 0.6;
      v.azimuth = 0.4 * double(f);
      ObjectCapture cap;
      INFO(families[f].name << " at " << d << " m");
      REQUIRE(capture_object(static_cast<Index>(f), v, 77 + f, CaptureParams{}, cap) == Status::ok);
      const ObjectKinds kinds = object_kinds(primitive_truth(cap.object).dimensions);
      CHECK(cap.cluster.cols() > (kinds.small || kinds.thin ? 100 : 200));  // rods and golf balls are small
      CHECK(cap.cls == families[f].cls);
      // The cluster is the object: every point close to its surface (noise and quantisation
      // at 1.5 m stay within ~2 cm), none on the table.
      Index near = 0;
      for (Index i = 0; i < cap.cluster.cols(); ++i) {
        const Eigen::Vector3d w = cap.T_world_camera * cap.cluster.col(i).cast<double>();
        near += std::abs(signed_distance(cap.object, w)) < 0.02;
        CHECK(w.z() > CaptureParams{}.min_height);
      }
      CHECK(near >= cap.cluster.cols() * 99 / 100);
    }
  }
  for (int c = 0; c < 3; ++c) {
    CHECK(in_scenes[c] >= 3);  // every class has three families in the default scenes
    CHECK(others[c] >= 2);     // and two more, for the data sets and named scenes
  }
  ObjectCapture cap;
  CHECK(capture_object(-1, View{}, 1, CaptureParams{}, cap) == Status::invalid_argument);
  CHECK(capture_object(999, View{}, 1, CaptureParams{}, cap) == Status::invalid_argument);
  CHECK(find_object_family("teapot") == -1);
}

namespace {

DatasetParams small_dataset() {
  DatasetParams p;
  p.objects_per_family = 2;
  p.views_per_object = 1;
  p.validation_every = 2;  // object #1 of each family validates
  return p;
}

// No object and no group on both sides of the split.
void check_split(const std::vector<DatasetSample>& samples) {
  std::map<std::string, bool> side;
  for (const auto& s : samples) {
    const auto [it, fresh] = side.emplace(s.group, s.validation);
    if (!fresh) CHECK(it->second == s.validation);
  }
}

}  // namespace

TEST_CASE("data sets are deterministic and split by object", "[sim][objects]") {
  const DatasetParams p = small_dataset();
  Dataset a, b;
  REQUIRE(make_dataset(p, DescriptorSettings{}, a).ok);
  REQUIRE(make_dataset(p, DescriptorSettings{}, b).ok);
  REQUIRE(a.samples.size() == b.samples.size());
  CHECK(a.objects == 2 * static_cast<Index>(object_families().size()));
  CHECK(static_cast<Index>(a.samples.size()) + a.failed == a.objects);
  for (std::size_t i = 0; i < a.samples.size(); ++i) {
    CHECK(a.samples[i].grsd.bins == b.samples[i].grsd.bins);
    CHECK(a.samples[i].gpcsd.bins == b.samples[i].gpcsd.bins);
    CHECK(a.samples[i].points == b.samples[i].points);
    const auto& s = a.samples[i];
    CHECK(s.family >= 0);
    CHECK_FALSE(s.other);
    CHECK(s.cls == object_families()[static_cast<std::size_t>(s.family)].cls);
    CHECK(s.validation == (s.object.back() == '1'));  // "family#1"
    CHECK(s.view.distance >= p.min_distance);
    CHECK(s.view.distance < p.max_distance);
    CHECK(s.view.elevation >= p.min_elevation);
    CHECK(s.view.elevation < p.max_elevation);
  }
  check_split(a.samples);
  DatasetParams bad = p;
  bad.validation_every = 1;
  CHECK_FALSE(make_dataset(bad, DescriptorSettings{}, a).ok);
}

TEST_CASE("data sets do not depend on the number of threads", "[sim][objects][threads]") {
  DatasetParams p = small_dataset();
  p.objects_per_family = 1;
  p.views_per_object = 2;
  Dataset one, two;
  REQUIRE(make_dataset(p, DescriptorSettings{}, one).ok);
  p.threads = 2;
  REQUIRE(make_dataset(p, DescriptorSettings{}, two).ok);
  REQUIRE(one.samples.size() == two.samples.size());
  for (std::size_t i = 0; i < one.samples.size(); ++i) {
    CHECK(one.samples[i].object == two.samples[i].object);
    CHECK(one.samples[i].grsd.bins == two.samples[i].grsd.bins);
    CHECK(one.samples[i].gpcsd.bins == two.samples[i].gpcsd.bins);
  }
  // The two views of one object are of the same object, from other places.
  CHECK(one.samples[0].object == one.samples[1].object);
  CHECK(one.samples[0].view.azimuth != one.samples[1].view.azimuth);
}

TEST_CASE("object kinds: flat, thin and small by the sorted extents", "[sim][objects]") {
  const ObjectKinds tuna = object_kinds({0.086, 0.033, 0.086});  // any order
  CHECK(tuna.flat);
  CHECK_FALSE(tuna.thin);
  CHECK_FALSE(tuna.small);
  const ObjectKinds marker = object_kinds({0.019, 0.019, 0.13});
  CHECK(marker.thin);
  CHECK_FALSE(marker.flat);  // c = b: round, not flat
  const ObjectKinds golf = object_kinds({0.043, 0.043, 0.043});
  CHECK(golf.small);
  CHECK_FALSE(golf.flat);
  CHECK_FALSE(golf.thin);
  const ObjectKinds carton = object_kinds({0.07, 0.07, 0.22});
  CHECK_FALSE((carton.flat || carton.thin || carton.small));
}

TEST_CASE("data sets with scanned meshes: families kept together, other objects marked", "[sim][objects][data]") {
  // A small catalogue of the real meshes (Google Scanned Objects, CC BY 4.0): two boxes of one
  // family, a box, a jar, the ball and an open pot, linked into a folder with its own labels.json.
  const std::string real = test::shared_mesh_path("labels.json");
  if (!test::present(real)) return;
  const std::string dir = std::string(P_tmpdir) + "/surfgrasp_dataset_meshes";
  std::system(("rm -rf '" + dir + "' && mkdir -p '" + dir + "'").c_str());
  const char* names[] = {"Perricone_MD_No_Bronzer_Bronzer", "Perricone_MD_No_Lipstick_Lipstick",
                         "Beetle_Adventure_Racing_Nintendo_64", "Threshold_Ramekin_White_Porcelain",
                         "Toys_R_Us_Treat_Dispenser_Smart_Puzzle_Foobler", "Ecoforms_Plant_Container_Urn_55_Avocado"};
  std::vector<ScannedObject> all;
  REQUIRE(read_scanned_catalogue(SURFGRASP_SHARED_MESH_DIR, all).ok);
  std::ofstream labels(dir + "/labels.json");
  labels << "{\"objects\": {";
  for (std::size_t i = 0; i < 6; ++i) {
    const auto it = std::find_if(all.begin(), all.end(), [&](const ScannedObject& o) { return o.name == names[i]; });
    REQUIRE(it != all.end());
    std::system(("ln -s '" + test::shared_mesh_path(std::string(names[i]) + ".obj") + "' '" + dir + "/'").c_str());
    labels << (i ? ", " : "") << "\"" << it->name << "\": {\"class\": \"" << to_string(it->label)
           << "\", \"extents_m\": [" << it->extents.x() << ", " << it->extents.y() << ", " << it->extents.z()
           << "], \"stats\": {\"fill\": " << it->fill << ", \"circularity\": " << it->circularity
           << ", \"sphericity\": " << it->sphericity << "}" << (i < 2 ? ", \"family\": \"perricone\"" : "") << "}";
  }
  labels << "}}";
  labels.close();
  DatasetParams p;
  p.objects_per_family = 0;
  p.mesh_dir = dir;
  p.views_per_mesh = 3;
  p.validation_every = 2;
  Dataset d;
  const io::IoResult r = make_dataset(p, DescriptorSettings{}, d);
  INFO(r.message);
  REQUIRE(r.ok);
  CHECK(d.objects == 6);
  CHECK(static_cast<Index>(d.samples.size()) + d.failed == 18);
  check_split(d.samples);
  std::map<std::string, int> poses;
  for (const auto& s : d.samples) {
    CHECK(s.family == -1);
    CHECK(s.other == (s.object == "Ecoforms_Plant_Container_Urn_55_Avocado"));
    if (s.object.rfind("Perricone", 0) == 0) CHECK(s.group == "perricone");
    if (s.object == "Threshold_Ramekin_White_Porcelain") CHECK(s.cls == PrimitiveClass::cylinder);
    ++poses[to_string(s.pose)];
  }
  CHECK(poses.size() == 3);  // upright, lying and tilted
  // A catalogue that names a mesh that is not there is rejected, naming the file.
  std::system(("rm '" + dir + "/Beetle_Adventure_Racing_Nintendo_64.obj'").c_str());
  const io::IoResult missing = make_dataset(p, DescriptorSettings{}, d);
  CHECK_FALSE(missing.ok);
  CHECK(missing.message.find("Beetle_Adventure_Racing_Nintendo_64.obj: cannot open file") != std::string::npos);
  std::system(("rm -rf '" + dir + "'").c_str());
}

TEST_CASE("make_object: every family's object rests on the table; primitive_truth bounds it", "[sim][objects]") {
  const auto families = object_families();
  for (std::size_t f = 0; f < families.size(); ++f) {
    CAPTURE(families[f].name);
    Rng rng(40 + f), again(40 + f);
    Shape s, t;
    REQUIRE(make_object(static_cast<Index>(f), rng, s));
    REQUIRE(make_object(static_cast<Index>(f), again, t));
    CHECK(s.T_world_shape.matrix() == t.T_world_shape.matrix());  // the seed fixes it
    CHECK(s.size == t.size);
    // Sampled surface points: the lowest touches the table (z = 0, within 2 mm), none is below.
    Rng srng(7);
    const SurfaceSample sample = sample_surface(s, 4000, 0.0, srng);
    double lowest = 1e9;
    for (Index i = 0; i < sample.points.cols(); ++i) lowest = std::min(lowest, sample.points(2, i));
    CHECK(lowest > -1e-6);
    CHECK(lowest < 0.002);
    // The truth's primitive: its class is the shape's kind, and every point lies inside its
    // box (centre, axes, full dimensions), 1 mm of slack.
    const ObjectTruth truth = primitive_truth(s);
    CHECK(truth.center.allFinite());
    CHECK((truth.axes.transpose() * truth.axes - Eigen::Matrix3d::Identity()).norm() < 1e-9);
    CHECK(truth.dimensions.minCoeff() > 0.0);
    Index outside = 0;
    for (Index i = 0; i < sample.points.cols(); ++i) {
      const Eigen::Vector3d local = truth.axes.transpose() * (sample.points.col(i) - truth.center);
      outside += (local.cwiseAbs() - 0.5 * truth.dimensions).maxCoeff() > 0.001;
    }
    CHECK(outside == 0);
    if (s.type == ShapeType::mesh) CHECK(truth.radius > 0.0);  // a mesh's truth is its bounds
    else CHECK(truth.cls == families[f].cls);
    if (truth.cls != PrimitiveClass::box) CHECK(truth.radius > 0.0);
  }
  Rng rng(1);
  Shape s;
  CHECK_FALSE(make_object(-1, rng, s));
  CHECK_FALSE(make_object(static_cast<Index>(families.size()), rng, s));
}

TEST_CASE("primitive_truth of the analytic shapes, by hand", "[sim][objects]") {
  const Eigen::Isometry3d at = Eigen::Translation3d(0.1, 0.2, 0.3) * Eigen::AngleAxisd(0.5, Eigen::Vector3d::UnitZ());
  const ObjectTruth ball = primitive_truth(Shape::sphere(0.04, at));
  CHECK(ball.cls == PrimitiveClass::sphere);
  CHECK(ball.radius == 0.04);
  CHECK(ball.dimensions == Eigen::Vector3d::Constant(0.08));
  CHECK((ball.center - Eigen::Vector3d(0.1, 0.2, 0.3)).norm() < 1e-15);
  const ObjectTruth can = primitive_truth(Shape::cylinder(0.03, 0.12, true, at));
  CHECK(can.cls == PrimitiveClass::cylinder);
  CHECK(can.radius == 0.03);
  CHECK(can.dimensions == Eigen::Vector3d(0.06, 0.06, 0.12));
  CHECK((can.axes - at.linear()).norm() < 1e-15);  // the axis is column 2
  const ObjectTruth box = primitive_truth(Shape::box(0.2, 0.1, 0.05, at));
  CHECK(box.cls == PrimitiveClass::box);
  CHECK(box.dimensions == Eigen::Vector3d(0.2, 0.1, 0.05));
  // A revolved profile: its bounding cylinder, centred on the profile's height.
  const ObjectTruth cup = primitive_truth(Shape::revolved({{0.0, 0.0}, {0.03, 0.0}, {0.04, 0.1}, {0.0, 0.1}}, at));
  CHECK(cup.cls == PrimitiveClass::cylinder);
  CHECK(cup.radius == 0.04);
  CHECK(cup.dimensions.z() == Approx(0.1));
  CHECK((cup.center - at * Eigen::Vector3d(0, 0, 0.05)).norm() < 1e-15);
}
