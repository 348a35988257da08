// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: 2026 surfgrasp contributors
// Instruction counts per stage of one steady-state frame, for callgrind (they hold across machines
// of one instruction set, where times do not). Run through scripts/callgrind_stages.sh:
//
//   valgrind --tool=callgrind --collect-atstart=no build/release/bench/callgrind_stages FRAME
//
// FRAME: mug | milk (PCL's scenes in ../shared/data) | sim1 | sim2 | sim3 (simulated 640x480).
// Every stage runs once to size its memory, then again with collection on, and callgrind dumps its
// count under the stage's name: the support plane, the clusters, the clusters' features
// (normals, voxel labels, descriptor), the classifier, the whole scene analysis, the grasps, and the
// Pipeline's whole frame. Serial, the Pipeline's parameters (native kd-trees).

#include <valgrind/callgrind.h>

#include <cstdio>
#include <cstring>
#include <fstream>
#include <string>

#include "surfgrasp/classify/model_io.hpp"
#include "surfgrasp/io/cloud.hpp"
#include "surfgrasp/pipeline.hpp"
#include "surfgrasp/sim/scenes.hpp"

using namespace surfgrasp;

namespace {

bool load(const std::string& name, Matrix3Xf& points, Index& width, Index& height) {
  if (name == "mug" || name == "milk") {
    const std::string path = std::string(SURFGRASP_SHARED_DATA_DIR) +
                             (name == "mug" ? "/table_scene_mug_stereo_textured.pcd" : "/milk_cartoon_all_small_clorox.pcd");
    io::Cloud c;
    const io::IoResult r = io::read_cloud(path, c);
    if (!r.ok) {
      std::fprintf(stderr, "%s\n", r.message.c_str());
      return false;
    }
    points = c.xyz<float>();
    width = static_cast<Index>(c.width);
    height = static_cast<Index>(c.height);
    return true;
  }
  if (name.rfind("sim", 0) == 0 && name.size() == 4 && name[3] >= '1' && name[3] <= '9') {
    sim::TableScene s;
    if (sim::make_table_scene(static_cast<std::uint64_t>(name[3] - '0'), {}, s) != Status::ok) return false;
    points = s.frame.points.cast<float>();
    width = s.frame.width;
    height = s.frame.height;
    return true;
  }
  std::fprintf(stderr, "unknown frame '%s' (mug, milk, sim1 .. sim9)\n", name.c_str());
  return false;
}

// Runs `stage` once unmeasured (sizing its memory), then once measured, dumped as `name`.
template <class F>
void measure(const char* name, F&& stage) {
  stage();
  CALLGRIND_ZERO_STATS;
  CALLGRIND_TOGGLE_COLLECT;
  stage();
  CALLGRIND_TOGGLE_COLLECT;
  CALLGRIND_DUMP_STATS_AT(name);
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 2) {
    std::fprintf(stderr, "usage: %s mug|milk|sim1|sim2|sim3\n", argv[0]);
    return 2;
  }
  Matrix3Xf points;
  Index width = 0, height = 0;
  if (!load(argv[1], points, width, height)) return 1;
  const PointSpan<float> pts = make_point_span(points);
  const PipelineParams params;
  const SceneParams& sp = params.scene;
  const SerialChain arm = jaco2_arm();

  SceneWorkspace<float> ws;
  SupportPlane support;
  measure("support_plane", [&] { find_support_plane(pts, sp.support, ws.support, support); });
  if (support.status != Status::ok) {
    std::fprintf(stderr, "no support plane: %s\n", to_string(support.status));
    return 1;
  }
  ClusterParams cp;
  cp.tolerance = static_cast<float>(sp.cluster_tolerance);
  cp.min_size = sp.min_cluster;
  cp.max_size = sp.max_cluster;
  measure("clusters", [&] {
    grid_clusters(pts, width, height, Span<const Index>(support.above), cp, sp.grid_window, ws.cluster, ws.clusters);
  });
  const MlpModel& model = builtin_model(sp.descriptor);
  NeighborIndexParams tp;
  tp.backend = sp.tree;
  ws.describer.set_tree_params(tp);
  std::vector<Descriptor> descriptors(ws.clusters.clusters.size());
  // As the scene analysis does: the normals on the image grid when the frame is a pinhole grid,
  // the fit carried from the frame before (measure() runs the stage twice, the second counted: a
  // steady-state frame measures the carried fit's slack on the points above the support, and fits
  // the whole frame afresh only when it no longer holds).
  CarriedProjection projection;
  measure("features", [&] {
    const bool on_grid = sp.grid_normals && carry_grid_projection(pts, width, height, Span<const Index>(support.above),
                                                                  sp.grid_max_slack, projection);
    for (std::size_t k = 0; k < ws.clusters.clusters.size(); ++k) {
      const std::vector<Index>& idx = ws.clusters.clusters[k].indices;
      ws.local.resize(idx.size());
      for (std::size_t j = 0; j < idx.size(); ++j) ws.local[j] = points.col(idx[j]);
      if (on_grid && ws.grid.build(pts, width, height, Span<const Index>(idx), projection.fit) == Status::ok) {
        (void)ws.describer.describe(make_point_span(ws.local), model.settings, model.descriptor, descriptors[k],
                                    sp.viewpoint.cast<float>(), ws.grid);
      } else {
        (void)ws.describer.describe(make_point_span(ws.local), model.settings, model.descriptor, descriptors[k],
                                    sp.viewpoint.cast<float>());
      }
    }
  });
  std::vector<Classification> classes(descriptors.size());
  measure("classify", [&] {
    for (std::size_t k = 0; k < descriptors.size(); ++k) classes[k] = classify(model, descriptors[k]);
  });
  SceneResult scene;
  measure("scene", [&] { analyze_table_top(pts, width, height, sp, ws, scene); });
  GraspWorkspace<float> gws;
  GraspPlan plan;
  measure("grasps", [&] { plan_grasps(scene, pts, arm, params.grasps, gws, plan); });
  Pipeline<float> pipeline(arm, params);
  measure("frame", [&] { (void)pipeline.process(pts, width, height); });
  std::printf("%s: %zu clusters, %zu objects, selected object %d\n", argv[1], classes.size(), scene.objects.size(),
              plan.selected_object);
  return 0;
}
