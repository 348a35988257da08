// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: 2026 surfgrasp contributors
// The MLP: forward pass against a hand computation, zero allocation, the model file (round trip,
// every malformed case), the built-in models, deterministic training, and a real carton.

#define SURFGRASP_ALLOC_GUARD_DEFINE
#include "support/alloc_guard.hpp"

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <string>

#include "support/catch.hpp"
#include "support/shared_data.hpp"
#include "surfgrasp/classify/model_io.hpp"
#include "surfgrasp/classify/train.hpp"
#include "surfgrasp/io/cloud.hpp"
#include "surfgrasp/sim/dataset.hpp"
#include "surfgrasp/sim/random.hpp"

using namespace surfgrasp;

namespace {

// A model whose output is easy to work out by hand: inputs used raw (mean 0, inv_std 1), hidden
// unit j sees input j with weight 1 (and bias 0.1 j), output c sums hidden units with weight
// (c + 1) / 10 and bias -c.
MlpModel hand_model() {
  MlpModel m;
  m.descriptor = DescriptorKind::grsd;
  m.inputs = kGrsdBins;
  for (int j = 0; j < kMlpHidden; ++j) {
    m.w1(j, j) = 1.0f;
    m.b1(j) = 0.1f * j;
  }
  for (int c = 0; c < 3; ++c) {
    for (int j = 0; j < kMlpHidden; ++j) m.w2(c, j) = (c + 1) / 10.0f;
    m.b2(c) = -float(c);
  }
  return m;
}

Descriptor grsd_of(std::initializer_list<float> first_bins) {
  Descriptor d;
  d.kind = DescriptorKind::grsd;
  int b = 0;
  for (const float v : first_bins) d.bins[static_cast<std::size_t>(b++)] = v;
  return d;
}

}  // namespace

TEST_CASE("MLP forward pass: hand-computed case", "[classify]") {
  const MlpModel m = hand_model();
  // Raw bins 1, 2, 1 (sum 4): inputs 0.25, 0.5, 0.25, then zeros.
  const Descriptor d = grsd_of({1, 2, 1});
  double h_sum = 0;
  const double x[3] = {0.25, 0.5, 0.25};
  for (int j = 0; j < kMlpHidden; ++j) h_sum += std::tanh((j < 3 ? x[j] : 0.0) + 0.1 * j);
  double s[3], z = 0;
  for (int c = 0; c < 3; ++c) z += (s[c] = std::exp((c + 1) / 10.0 * h_sum - c));
  const Classification out = classify(m, d);
  REQUIRE(out.status == Status::ok);
  for (int c = 0; c < 3; ++c) CHECK(out.scores[static_cast<std::size_t>(c)] == Approx(s[c] / z).epsilon(1e-6));
  int best = 0;
  for (int c = 1; c < 3; ++c)
    if (s[c] > s[best]) best = c;
  CHECK(static_cast<int>(out.cls) == best);
  CHECK(out.scores[0] + out.scores[1] + out.scores[2] == Approx(1.0f));

  // A descriptor of the other kind is refused, with NaN scores.
  Descriptor other = d;
  other.kind = DescriptorKind::gpcsd;
  const Classification bad = classify(m, other);
  CHECK(bad.status == Status::invalid_argument);
  CHECK(std::isnan(bad.scores[0]));
  // An empty descriptor is all-zero input: defined, no NaN.
  const Classification empty = classify(m, grsd_of({}));
  CHECK(std::isfinite(empty.scores[0]));
}

TEST_CASE("MLP inference allocates nothing", "[classify][alloc]") {
  SURFGRASP_CHECK_ALLOCATION_COUNTER();
  const MlpModel& m = builtin_model(DescriptorKind::gpcsd);
  Descriptor d;
  d.kind = DescriptorKind::gpcsd;
  for (int b = 0; b < kGpcsdBins; ++b) d.bins[static_cast<std::size_t>(b)] = float(b % 5);
  d.voxels = 40;
  float sink = 0;
  std::size_t allocations;
  {
    test::AllocGuard guard;
    for (int i = 0; i < 1000; ++i) sink += classify(m, d).scores[1];
    allocations = guard.count();
  }
  CHECK(allocations == 0);
  CHECK(std::isfinite(sink));
}

TEST_CASE("model file: round trip is exact", "[classify][model]") {
  for (const DescriptorKind k : {DescriptorKind::grsd, DescriptorKind::gpcsd}) {
    const MlpModel& a = builtin_model(k);
    CHECK(a.descriptor == k);
    CHECK(a.inputs == descriptor_size(k));
    MlpModel b;
    const std::string text = format_model(a);
    REQUIRE(parse_model(text, "<round trip>", b));
    CHECK(b.w1 == a.w1);
    CHECK(b.b1 == a.b1);
    CHECK(b.w2 == a.w2);
    CHECK(b.b2 == a.b2);
    CHECK(b.mean == a.mean);
    CHECK(b.inv_std == a.inv_std);
    CHECK(b.settings.voxel == a.settings.voxel);
    CHECK(b.settings.rsd_method == a.settings.rsd_method);
    CHECK(format_model(b) == text);
  }
}

TEST_CASE("model file: the shipped text, saved and loaded back; a file that cannot be written", "[classify][model]") {
  for (const DescriptorKind k : {DescriptorKind::grsd, DescriptorKind::gpcsd}) {
    CAPTURE(to_string(k));
    // The compiled-in text is the model builtin_model() gives.
    MlpModel from_text;
    REQUIRE(parse_model(builtin_model_text(k), "<builtin>", from_text));
    CHECK(format_model(from_text) == format_model(builtin_model(k)));
    CHECK(builtin_model_text(k).find(std::string("descriptor ") + to_string(k)) != std::string_view::npos);
    // save_model writes format_model's text; load_model reads the same model back.
    const std::string path = std::string(std::getenv("TMPDIR") ? std::getenv("TMPDIR") : "/tmp") + "/surfgrasp_test_model_" +
                             to_string(k) + ".txt";
    REQUIRE(save_model(path, builtin_model(k)));
    MlpModel loaded;
    REQUIRE(load_model(path, loaded));
    CHECK(format_model(loaded) == format_model(builtin_model(k)));
    std::remove(path.c_str());
  }
  const ModelResult r = save_model("/nonexistent/folder/m.txt", builtin_model(DescriptorKind::grsd));
  CHECK_FALSE(r.ok);
  CHECK(r.message.find("/nonexistent/folder/m.txt") != std::string::npos);
}

TEST_CASE("names: classes and descriptor kinds parse from their names and nothing else", "[classify]") {
  for (const PrimitiveClass c : {PrimitiveClass::box, PrimitiveClass::cylinder, PrimitiveClass::sphere}) {
    PrimitiveClass back = c == PrimitiveClass::box ? PrimitiveClass::sphere : PrimitiveClass::box;
    CHECK(parse_primitive_class(to_string(c), back));
    CHECK(back == c);
  }
  PrimitiveClass cls = PrimitiveClass::cylinder;
  for (const char* bad : {"", "Box", "boxes", "cone", "unknown", " box"}) {
    CAPTURE(bad);
    CHECK_FALSE(parse_primitive_class(bad, cls));
    CHECK(cls == PrimitiveClass::cylinder);  // untouched
  }
  for (const DescriptorKind k : {DescriptorKind::grsd, DescriptorKind::gpcsd}) {
    DescriptorKind back = k == DescriptorKind::grsd ? DescriptorKind::gpcsd : DescriptorKind::grsd;
    CHECK(parse_descriptor_kind(to_string(k), back));
    CHECK(back == k);
  }
  DescriptorKind kind = DescriptorKind::gpcsd;
  for (const char* bad : {"", "GRSD", "fpfh", "grsd ", "gpcs"}) {
    CAPTURE(bad);
    CHECK_FALSE(parse_descriptor_kind(bad, kind));
    CHECK(kind == DescriptorKind::gpcsd);
  }
}

TEST_CASE("ClusterDescriber: threads, another kd-tree backend and the grid stride, as set", "[classify][describer][threads]") {
  // A simulated carton capture: the descriptor does not depend on how the normals' neighbours are
  // found or on how many threads find them, but a strided grid approximates them.
  sim::ObjectCapture cap;
  sim::View v;
  v.elevation = 0.6;
  REQUIRE(sim::capture_object(sim::find_object_family("carton"), v, 5, sim::CaptureParams{}, cap) == Status::ok);
  const Matrix3Xf& pts = cap.cluster;
  const MlpModel& m = builtin_model(DescriptorKind::grsd);
  ClusterDescriber<float> base;
  Descriptor d0;
  REQUIRE(base.describe(make_point_span(pts), m.settings, DescriptorKind::grsd, d0) == Status::ok);
  CHECK(base.execution().threads == 1);
  CHECK(base.grid_stride() == 1);

  ClusterDescriber<float> threaded;
  Execution two = Execution::parallel(2);
  two.min_points_per_thread = 64;
  threaded.set_execution(two);
  CHECK(threaded.execution().threads == 2);
  Descriptor d1;
  REQUIRE(threaded.describe(make_point_span(pts), m.settings, DescriptorKind::grsd, d1) == Status::ok);
  CHECK(d1.bins == d0.bins);

  ClusterDescriber<float> native;
  NeighborIndexParams tp;
  tp.backend = NeighborBackend::native;
  native.set_tree_params(tp);
  CHECK(native.tree_params().backend == NeighborBackend::native);
  Descriptor d2;
  REQUIRE(native.describe(make_point_span(pts), m.settings, DescriptorKind::grsd, d2) == Status::ok);
  CHECK(d2.bins == d0.bins);

  ClusterDescriber<float> strided;
  strided.set_grid_stride(3);
  CHECK(strided.grid_stride() == 3);
}

TEST_CASE("model file: malformed or mismatched models are rejected with file, line and reason", "[classify][model]") {
  const std::string good = format_model(builtin_model(DescriptorKind::grsd));
  const auto replace = [&good](const std::string& from, const std::string& to) {
    std::string s = good;
    const auto at = s.find(from);
    REQUIRE(at != std::string::npos);
    return s.replace(at, from.size(), to);
  };
  struct Bad {
    std::string text;
    std::string reason;
  };
  const Bad cases[] = {
      {"", "unexpected end of file"},
      {replace("surfgrasp-mlp 1", "surfgrasp-mlp 7"), "format version 7"},
      {replace("surfgrasp-mlp", "not-a-model"), "expected 'surfgrasp-mlp'"},
      {replace("descriptor grsd", "descriptor fpfh"), "unknown descriptor 'fpfh'"},
      {replace("inputs 21", "inputs 24"), "does not match descriptor grsd"},
      {replace("hidden 10", "hidden 12"), "hidden 12 is not supported"},
      {replace("classes box cylinder sphere", "classes box sphere cylinder"), "class 1 must be 'cylinder'"},
      {replace("activation tanh", "activation relu"), "activation 'relu'"},
      {replace("voxel 0.025", "voxel -0.025"), "voxel must be positive"},
      {replace("rsd_method exact", "rsd_method fast"), "unknown rsd_method 'fast'"},
      {replace("\nb1", "\nb1 nan"), "non-finite value in b1"},
      {replace("\nb1", "\nb1 1e999"), "is not a number"},
      {replace("\nb1 ", "\nb1 x"), "is not a number"},
      {replace("\nb1 ", "\nb1 1e39 "), "value out of float range in b1"},
      {good.substr(0, good.size() / 2), ""},
      {good + "extra\n", "unexpected 'extra'"},
  };
  for (const auto& c : cases) {
    MlpModel m = hand_model();
    const MlpModel before = m;
    const ModelResult r = parse_model(c.text, "bad.txt", m);
    INFO(r.message);
    CHECK_FALSE(r.ok);
    CHECK(r.message.rfind("bad.txt:", 0) == 0);
    CHECK(r.message.find(c.reason) != std::string::npos);
    CHECK(format_model(m) == format_model(before));  // nothing written, in any field
  }
  MlpModel m;
  const ModelResult missing = load_model("/nonexistent/model.txt", m);
  CHECK_FALSE(missing.ok);
  CHECK(missing.message == "/nonexistent/model.txt: cannot open (No such file or directory)");
}

TEST_CASE("training: deterministic with a seed, learns a separable problem", "[classify][train]") {
  // Three classes told apart by which of three bins dominates, with seeded noise.
  TrainingSet ts;
  ts.kind = DescriptorKind::grsd;
  sim::Rng rng(5);
  for (int i = 0; i < 150; ++i) {
    const int c = i % 3;
    Descriptor d;
    for (int b = 0; b < kGrsdBins - 1; ++b) d.bins[static_cast<std::size_t>(b)] = float(rng.uniform(0, 5));
    d.bins[static_cast<std::size_t>(6 + 3 * c)] += 60.0f;
    ts.add(d, static_cast<PrimitiveClass>(c));
  }
  TrainParams p;
  p.max_epochs = 800;
  MlpModel a, b, other;
  TrainReport ra, rb, ro;
  REQUIRE(train_mlp(ts, {}, p, a, ra) == Status::ok);
  REQUIRE(train_mlp(ts, {}, p, b, rb) == Status::ok);
  CHECK(a.w1 == b.w1);
  CHECK(a.w2 == b.w2);
  CHECK(ra.best_epoch == rb.best_epoch);
  CHECK(ra.train_accuracy == 1.0);
  CHECK(ra.validation_accuracy == 1.0);
  CHECK(ra.train_size == 120);
  CHECK(ra.validation_size == 30);
  p.seed = 2;
  REQUIRE(train_mlp(ts, {}, p, other, ro) == Status::ok);
  CHECK(other.w1 != a.w1);

  SECTION("bad input") {
    TrainingSet two = ts;
    for (std::size_t i = 0; i < two.labels.size(); ++i)
      if (two.labels[i] == PrimitiveClass::sphere) two.labels[i] = PrimitiveClass::box;
    CHECK(train_mlp(two, {}, p, other, ro) == Status::too_few_points);
    p.validation_fraction = 0.95;
    CHECK(train_mlp(ts, {}, p, other, ro) == Status::invalid_argument);
    p = {};
    p.learning_rate = 0;
    CHECK(train_mlp(ts, {}, p, other, ro) == Status::invalid_argument);
    TrainingSet mismatched = ts;
    mismatched.labels.pop_back();
    CHECK(train_mlp(mismatched, {}, TrainParams{}, other, ro) == Status::invalid_argument);
  }
}

TEST_CASE("real data: milk.pcd (a milk carton) is a box", "[classify][data]") {
  io::Cloud cloud;
  if (!test::load_shared("milk.pcd", cloud)) return;
  const Matrix3Xf pts = cloud.xyz<float>();
  ClusterDescriber<float> describer;
  for (const DescriptorKind k : {DescriptorKind::grsd, DescriptorKind::gpcsd}) {
    const MlpModel& m = builtin_model(k);
    Descriptor d;
    REQUIRE(describer.describe(make_point_span(pts), m.settings, k, d) == Status::ok);
    const Classification c = classify(m, d);
    INFO(to_string(k) << " scores box " << c.scores[0] << " cylinder " << c.scores[1] << " sphere " << c.scores[2]);
    CHECK(c.cls == PrimitiveClass::box);
  }
}
