// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: 2026 surfgrasp contributors
// How well the table-top stage does on simulated scenes with known answers. Renders N scenes
// (sim/scenes.hpp: 3-6 household objects on a table over a floor, a Kinect v1 at 0.9-1.3 m),
// runs analyze_table_top() on each frame with its defaults (it is not told the camera pose) and
// matches every cluster to the object most of its pixels see. Per family: objects, found with one
// cluster, class right (final, and the MLP's alone), and the errors of the fitted primitive
// against the truth: centre, radius (spheres, cylinders), sides (boxes), in mm. Prints a Markdown
// table (docs/scene.md quotes it).
//
//   build/release/examples/scene_accuracy [scenes (default 40)] [seed (default 1)] [others | all] [meshes=DIR] [artefacts]
// (others: the families default scenes do not draw; all: every family; meshes=DIR: half the objects from the scanned
// catalogue DIR, ../shared/meshes/gso: Google Scanned Objects, CC BY 4.0; artefacts: every sensor artefact of
// docs/sim.md, with dark and shiny objects)

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <map>
#include <string>
#include <vector>

#include <surfgrasp/scene/table_top.hpp>
#include <surfgrasp/sim/scenes.hpp>

using namespace surfgrasp;

namespace {

struct Tally {
  int objects = 0, found = 0, one_cluster = 0, class_right = 0, mlp_right = 0, vetoes = 0;
  std::vector<double> center_mm, radius_mm, side_mm;
};

double quantile(std::vector<double> v, double q) {
  if (v.empty()) return std::nan("");
  std::sort(v.begin(), v.end());
  return v[static_cast<std::size_t>(q * double(v.size() - 1) + 0.5)];
}

void print_row(const char* name, const Tally& t) {
  const auto pct = [](int a, int b) { return b ? 100.0 * a / b : 0.0; };
  const auto mm = [](const std::vector<double>& v, double q) {
    static char buf[8][32];
    static int k = 0;
    char* b = buf[k++ % 8];
    if (v.empty()) std::snprintf(b, 32, "-");
    else std::snprintf(b, 32, "%.1f", quantile(v, q));
    return b;
  };
  std::printf("| %s | %d | %.0f %% | %.0f %% | %.0f %% | %.0f %% | %d | %s / %s | %s / %s | %s / %s |\n", name, t.objects,
              pct(t.found, t.objects), pct(t.one_cluster, t.objects), pct(t.class_right, t.objects),
              pct(t.mlp_right, t.objects), t.vetoes, mm(t.center_mm, 0.5), mm(t.center_mm, 0.95), mm(t.radius_mm, 0.5),
              mm(t.radius_mm, 0.95), mm(t.side_mm, 0.5), mm(t.side_mm, 0.95));
}

}  // namespace

int main(int argc, char** argv) {
  const int scenes = argc > 1 ? std::atoi(argv[1]) : 40;
  const std::uint64_t seed = argc > 2 ? std::strtoull(argv[2], nullptr, 10) : 1;
  bool others = false, every = false, meshes = false;
  sim::TableSceneParams sp;
  for (int a = 3; a < argc; ++a) {
    others = others || std::strcmp(argv[a], "others") == 0;  // the families default scenes do not draw
    every = every || std::strcmp(argv[a], "all") == 0;       // every family
    if (std::strcmp(argv[a], "artefacts") == 0) {              // the real sensor's artefacts, varied materials
      sp.noise = sim::KinectNoise::with_artefacts();
      sp.varied_materials = true;
    }
    if (std::strncmp(argv[a], "meshes=", 7) == 0) {          // and half the objects scanned
      meshes = true;
      if (const io::IoResult r = sim::load_scene_meshes(argv[a] + 7, /*with_other=*/true, sp.meshes); !r) {
        std::fprintf(stderr, "%s\n", r.message.c_str());
        return 1;
      }
    }
  }
  for (const auto& f : sim::object_families())
    if (every || (others && !f.in_scenes)) sp.families.emplace_back(f.name);
  const Index min_visible = 300;  // objects seen by fewer pixels are not counted (hidden behind others)
  std::map<std::string, Tally> by_family;
  Tally all, primitives;  // primitives: all but the scanned objects that are none of the three
  int phantom = 0, merged = 0, hidden = 0;
  double total_ms = 0.0;
  sim::Rng rng(seed);
  for (int s = 0; s < scenes; ++s) {
    sim::TableScene scene;
    if (sim::make_table_scene(rng.next(), sp, scene) != Status::ok) {
      std::fprintf(stderr, "scene %d: could not be made\n", s);
      return 1;
    }
    const Eigen::Matrix3Xf pts = scene.frame.points.cast<float>();
    const SceneResult r = analyze_table_top(make_point_span(pts), scene.frame.width, scene.frame.height);
    total_ms += r.timing.total;
    if (r.status != Status::ok) {
      std::fprintf(stderr, "scene %d: no support plane (%s)\n", s, to_string(r.status));
      continue;
    }
    const Eigen::Isometry3d T_cw = scene.T_world_camera.inverse();
    // Which object does each cluster see? (the shape most of its pixels hit)
    std::vector<int> owner(r.objects.size(), -1);
    for (std::size_t c = 0; c < r.objects.size(); ++c) {
      const sim::TruthMatch m = sim::match_truth(scene, r.objects[c].indices);
      owner[c] = static_cast<int>(m.object);
      if (owner[c] < 0) ++phantom;
      if (m.runner_up > m.votes / 5) ++merged;
    }
    for (std::size_t k = 0; k < scene.objects.size(); ++k) {
      const sim::ObjectTruth& t = scene.objects[k];
      if (t.visible_points < min_visible) {
        ++hidden;
        continue;
      }
      // A scanned object is counted by its class: its truth's geometry is its mesh's bounds only.
      const std::string family = t.mesh >= 0 ? std::string(t.other ? "scanned other (nearest " : "scanned ") +
                                                   to_string(t.cls) + (t.other ? ")" : "")
                                             : sim::object_families()[static_cast<std::size_t>(t.family)].name;
      Tally& f = by_family[family];
      std::vector<std::size_t> mine;
      for (std::size_t c = 0; c < r.objects.size(); ++c)
        if (owner[c] == static_cast<int>(k)) mine.push_back(c);
      Tally* prim = t.other ? nullptr : &primitives;
      for (Tally* x : {&f, &all, prim}) {
        if (!x) continue;
        ++x->objects;
        x->found += !mine.empty();
        x->one_cluster += mine.size() == 1;
      }
      if (mine.empty()) continue;
      // The largest cluster of the object speaks for it.
      const SceneObject& o = r.objects[mine.front()];
      const bool right = o.fit_status == Status::ok && o.cls == t.cls;
      for (Tally* x : {&f, &all, prim}) {
        if (!x) continue;
        x->class_right += right;
        x->mlp_right += o.classification.status == Status::ok && o.classification.cls == t.cls;
        x->vetoes += o.veto != Veto::none;
      }
      if (o.veto != Veto::none || !right)
        std::fprintf(stderr, "scene %d: %s (%ld px) seen as %s, the MLP said %s (%.2f), veto %s\n", s, family.c_str(),
                     static_cast<long>(t.visible_points), to_string(o.cls), to_string(o.classification.cls),
                     o.classification.scores[static_cast<std::size_t>(o.classification.cls)], to_string(o.veto));
      if (!right || t.mesh >= 0) continue;
      const Eigen::Vector3d c_true = T_cw * t.center;
      const double center = 1e3 * (o.pose.center - c_true).norm();
      double radius = std::nan(""), side = std::nan("");
      if (t.cls == PrimitiveClass::sphere) radius = 1e3 * std::abs(o.sphere.radius - t.radius);
      if (t.cls == PrimitiveClass::cylinder) radius = 1e3 * std::abs(o.cylinder.radius - t.radius);
      if (t.cls == PrimitiveClass::box) {
        // Sides compared sorted: the horizontal ones, then the height (the truth's z is up).
        double a = std::max(t.dimensions.x(), t.dimensions.y()), b = std::min(t.dimensions.x(), t.dimensions.y());
        side = 1e3 * std::max({std::abs(o.box.extents(0) - a), std::abs(o.box.extents(1) - b),
                               std::abs(o.box.extents(2) - t.dimensions.z())});
      }
      for (Tally* x : {&f, &all, prim}) {
        if (!x) continue;
        x->center_mm.push_back(center);
        if (std::isfinite(radius)) x->radius_mm.push_back(radius);
        if (std::isfinite(side)) x->side_mm.push_back(side);
      }
    }
  }
  std::printf("%d scenes (seed %llu%s%s%s), %d objects seen by >= %d pixels (%d more %s); "
              "%d clusters of no object, %d clusters of two; %.0f ms per frame on average\n\n",
              scenes, static_cast<unsigned long long>(seed),
              every ? ", every family" : others ? ", the families default scenes do not draw" : "",
              meshes ? ", half the objects scanned meshes" : "",
              sp.varied_materials ? ", every sensor artefact, dark and shiny objects" : "",
              all.objects,
              static_cast<int>(min_visible), hidden,
              sp.varied_materials ? "hidden behind others or too dark" : "hidden behind others", phantom, merged, total_ms / std::max(1, scenes));
  std::printf("| family | objects | found | one cluster | class right | MLP right | vetoes | centre mm (median / 95 %%) | "
              "radius mm | worst side mm |\n| --- | ---: | ---: | ---: | ---: | ---: | ---: | ---: | ---: | ---: |\n");
  for (const auto& [name, t] : by_family) print_row(name.c_str(), t);
  if (meshes) print_row("**all but other**", primitives);
  print_row("**all**", all);
  return 0;
}
