// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: 2026 surfgrasp contributors
// `surfgrasp scene` (a table-top frame to objects, classes, primitives and poses; --png draws it)
// and `surfgrasp render --scene` (simulated table-top frames with their ground truth).

#include <algorithm>
#include <array>
#include <cmath>
#include <fstream>
#include <iostream>
#include <memory>
#include <optional>

#include "commands.hpp"
#include "scene_picture.hpp"
#include "surfgrasp/classify/model_io.hpp"
#include "surfgrasp/grasp/intent.hpp"
#include "surfgrasp/pipeline.hpp"
#include "surfgrasp/scene_grasps.hpp"
#include "surfgrasp/scene_ply.hpp"
#include "surfgrasp/io/pcd.hpp"
#include "surfgrasp/scene/table_top.hpp"
#include "surfgrasp/sim/scenes.hpp"
#include "util.hpp"

namespace surfgrasp::cli {
namespace {

nlohmann::json primitive_json(const SceneObject& o) {
  nlohmann::json p;
  p["type"] = to_string(o.cls);
  switch (o.cls) {
    case PrimitiveClass::sphere:
      p["center"] = vec(o.sphere.center);
      p["radius"] = o.sphere.radius;
      break;
    case PrimitiveClass::cylinder:
      p["center"] = vec(o.cylinder.center);
      p["axis"] = vec(o.cylinder.axis);
      p["radius"] = o.cylinder.radius;
      p["height"] = o.cylinder.height;
      break;
    case PrimitiveClass::box:
      p["center"] = vec(o.box.center);
      p["axes"] = {vec(o.box.axes.col(0)), vec(o.box.axes.col(1)), vec(o.box.axes.col(2))};
      p["extents"] = vec(o.box.extents);
      break;
  }
  p["inliers"] = o.inliers;
  p["rms"] = o.rms;
  return p;
}

}  // namespace

// The whole chain on one file, run by the library's Pipeline with its defaults (the options
// change only what they name): the scene, its grasps ranked for the arm, the selection.
struct SceneRun {
  io::Cloud cloud;
  Matrix3Xf pts;
  std::optional<Eigen::Isometry3d> camera_pose;  // given
  std::unique_ptr<MlpModel> model;               // --model: the pipeline's scene points at it
  std::unique_ptr<Pipeline<float>> pipeline;
  const SceneResult& scene() const { return pipeline->scene(); }
  const GraspPlan& plan() const { return pipeline->plan(); }
};

namespace {

PipelineParams pipeline_params(const SceneOptions& o, const std::optional<Eigen::Isometry3d>& camera_pose,
                               std::unique_ptr<MlpModel>& model) {
  PipelineParams params;
  SceneParams& prm = params.scene;
  prm.descriptor = o.descriptor == "gpcsd" ? DescriptorKind::gpcsd : DescriptorKind::grsd;
  prm.seed = o.seed;
  prm.cluster_tolerance = o.tolerance;
  prm.use_grid = o.clusters == "grid";
  prm.grid_window = o.grid_window;
  prm.grid_normal_stride = o.normal_stride;
  prm.execution = Execution::parallel(o.threads);
  if (!o.model.empty()) {
    model = std::make_unique<MlpModel>();
    if (const ModelResult m = load_model(o.model, *model); !m) throw CommandError{m.message};
    if (model->descriptor != prm.descriptor && o.descriptor_given)
      throw CommandError{o.model + ": a " + std::string(to_string(model->descriptor)) + " model, not " + o.descriptor};
    prm.descriptor = model->descriptor;
    prm.model = model.get();
  }
  if (o.up) {
    const std::vector<double> u = parse_numbers(*o.up, 3, "--up");
    prm.support.up = Eigen::Vector3d(u[0], u[1], u[2]);
    if (!(prm.support.up.norm() > 0.0)) throw CommandError{"--up: the zero vector has no direction"};
    prm.support.up.normalize();
  }
  params.grasps.camera_pose = camera_pose;  // grasps: candidates per object, ranked for the arm (docs/grasps.md)
  return params;
}

}  // namespace

SceneRun compute_scene(const SceneOptions& o) {
  refuse_overwrite(o.png, {o.scene}, "--png");
  refuse_overwrite(o.ply, {o.scene}, "--ply");
  SceneRun run;
  run.cloud = load_cloud(o.scene);
  run.pts = points_in_metres(run.cloud, o.scene);
  SerialChain arm;
  if (!arm_by_name(o.arm.c_str(), arm)) throw CommandError{"--arm: unknown arm '" + o.arm + "'"};
  if (o.camera_pose) {
    const std::vector<double> v = parse_numbers(*o.camera_pose, 7, "--camera-pose");
    const Eigen::Quaterniond q = parse_quaternion(v[3], v[4], v[5], v[6], "--camera-pose");
    Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
    T.linear() = q.toRotationMatrix();
    T.translation() = Eigen::Vector3d(v[0], v[1], v[2]);
    run.camera_pose = T;
  }
  run.pipeline = std::make_unique<Pipeline<float>>(arm, pipeline_params(o, run.camera_pose, run.model));
  const Status st = run.pipeline->process(make_point_span(run.pts), static_cast<Index>(run.cloud.width),
                                          static_cast<Index>(run.cloud.height));
  const SceneResult& r = run.scene();
  if (r.status != Status::ok)
    throw CommandError{o.scene + ": no supporting plane found (" + std::string(to_string(r.status)) + ")"};
  check(st, o.scene + ": grasps");
  return run;
}

namespace {

nlohmann::json grasp_json(const RankedGrasp& rg) {
  const Grasp& g = rg.grasp;
  return {{"type", to_string(g.type)},
          {"position", vec(g.position)},
          {"orientation", quat(g.orientation)},
          {"approach", vec(g.approach)},
          {"closing", vec(g.closing)},
          {"width", g.width},
          {"pregrasp", vec(g.pregrasp)},
          {"kappa", rg.kappa},
          {"reachable", rg.reachable},
          {"collision_free", rg.collision_free},
          {"ik_solutions", rg.solutions},
          {"base_position", vec(rg.base_position)},
          {"base_orientation", quat(rg.base_orientation)}};
}

// One object: its cluster, the MLP's verdict, the fit and pose (null where there is none), and
// its grasps ranked best first.
nlohmann::json object_json(const SceneObject& ob, const std::vector<RankedGrasp>& ranked) {
  nlohmann::json jo;
  jo["id"] = ob.id;
  jo["points"] = ob.indices.size();
  jo["centroid"] = vec(ob.centroid);
  if (ob.classification.status == Status::ok) {
    jo["class"] = to_string(ob.cls);
    jo["mlp_class"] = to_string(ob.classification.cls);
    jo["scores"] = {{"box", ob.classification.scores[0]},
                    {"cylinder", ob.classification.scores[1]},
                    {"sphere", ob.classification.scores[2]}};
  } else {
    jo["class"] = nullptr;
    jo["mlp_class"] = nullptr;
    jo["scores"] = nullptr;
  }
  jo["veto"] = to_string(ob.veto);
  jo["plausible"] = ob.plausible;
  jo["confident"] = ob.confident;
  jo["fit_status"] = to_string(ob.fit_status);
  if (ob.fit_status == Status::ok) {
    jo["primitive"] = primitive_json(ob);
    jo["pose"] = {{"position", vec(ob.pose.center)},
                  {"orientation", quat(ob.pose.orientation)},
                  {"dimensions", vec(ob.pose.dimensions)}};
  } else {
    jo["primitive"] = nullptr;
    jo["pose"] = nullptr;
  }
  nlohmann::json grasps = nlohmann::json::array();
  for (const RankedGrasp& rg : ranked) grasps.push_back(grasp_json(rg));
  jo["grasps"] = grasps;
  return jo;
}

}  // namespace

int run_scene(const SceneOptions& o) {
  const SceneRun run = compute_scene(o);
  const SceneResult& r = run.scene();
  const GraspPlan& plan = run.plan();
  const io::Cloud& cloud = run.cloud;
  nlohmann::json j;
  j["file"] = o.scene;
  j["organized"] = r.organized;
  if (r.layout != Status::ok)
    j["warning"] = std::to_string(cloud.width) + "x" + std::to_string(cloud.height) +
                   ": the points do not sit on a pinhole grid of this width x height; analysed as an unorganized cloud";
  const Plane& pl = r.support.plane;
  j["plane"] = {{"coefficients", {pl.normal.x(), pl.normal.y(), pl.normal.z(), pl.d}},
                {"inliers", r.support.inliers.size()},
                {"rms", r.support.rms},
                {"above", r.support.above.size()}};
  nlohmann::json objects = nlohmann::json::array();
  for (std::size_t k = 0; k < r.objects.size(); ++k) objects.push_back(object_json(r.objects[k], plan.ranked[k]));
  j["objects"] = objects;
  if (plan.selected_object >= 0)
    j["selected"] = {{"object", r.objects[static_cast<std::size_t>(plan.selected_object)].id},
                     {"grasp", plan.selected_grasp}};
  else
    j["selected"] = nullptr;
  j["arm"] = run.pipeline->arm().name;
  const Eigen::Isometry3d& T_base_camera = plan.T_base_camera;
  const Eigen::Quaterniond qc(T_base_camera.linear());
  j["camera_pose"] = {{"position", vec(T_base_camera.translation())}, {"orientation", quat(qc)},
                      {"default", !run.camera_pose.has_value()}};
  const PipelineTiming& tm = run.pipeline->timing();
  j["timing_ms"] = {{"support_plane", tm.scene.support_plane}, {"clusters", tm.scene.clusters},
                    {"features", tm.scene.features},           {"classify", tm.scene.classify},
                    {"fit", tm.scene.fit},                     {"grasps", tm.grasps},
                    {"total", tm.total},
                    // A command is a fresh process: its frame is a first frame (docs/pipeline.md).
                    {"first_frame", true}};
  if (!o.png.empty()) {
    const std::size_t slash = o.scene.find_last_of('/');
    write_scene_png(o.png, run.pts, cloud_colours(cloud), r, plan.ranked, plan.selected_object,
                    slash == std::string::npos ? o.scene : o.scene.substr(slash + 1));
    j["png"] = o.png;
  }
  if (!o.ply.empty()) {
    const SceneMesh mesh = scene_mesh(make_point_span(run.pts), r, plan);
    if (const io::IoResult w = write_ply_mesh(o.ply, mesh); !w) throw CommandError{w.message};
    j["ply"] = o.ply;
  }
  print_json(j);
  return 0;
}

int run_intent(const IntentOptions& o) {
  // The trajectory first: a malformed file is rejected whole before any work.
  struct Row {
    double t;
    Eigen::Isometry3d pose;
  };
  std::vector<Row> rows;
  {
    std::ifstream in(o.trajectory);
    if (!in) throw CommandError{o.trajectory + ": cannot open the trajectory"};
    std::string line;
    int number = 0;
    while (std::getline(in, line)) {
      ++number;
      if (!line.empty() && line.back() == '\r') line.pop_back();
      if (line.empty() || line[0] == '#') continue;
      if (rows.empty() && (line[0] == 't' || line[0] == 'T')) continue;  // a header
      const std::string where = o.trajectory + ":" + std::to_string(number);
      std::vector<double> v;
      try {
        v = parse_numbers(line, 8, where);
      } catch (const CommandError& e) {
        throw CommandError{e.message + " (expected t,x,y,z,qw,qx,qy,qz)"};
      }
      const Eigen::Quaterniond q = parse_quaternion(v[4], v[5], v[6], v[7], where);
      if (!rows.empty() && !(v[0] >= rows.back().t)) throw CommandError{where + ": time goes backwards"};
      Row r{v[0], Eigen::Isometry3d::Identity()};
      r.pose.linear() = q.toRotationMatrix();
      r.pose.translation() = Eigen::Vector3d(v[1], v[2], v[3]);
      rows.push_back(r);
    }
    if (rows.empty()) throw CommandError{o.trajectory + ": no poses"};
  }
  const SceneRun run = compute_scene(o.scene);
  // Every collision-free grasp of every plausible object is a goal.
  std::vector<std::pair<int, int>> owner;  // (object index, grasp index in its ranked list)
  const std::vector<Eigen::Isometry3d> goals = grasp_goals(run.plan(), run.scene(), &owner);
  if (goals.empty()) throw CommandError{o.scene.scene + ": no collision-free grasp to infer among"};
  IntentFilter filter(goals);
  for (const Row& row : rows) {
    const IntentFilter::Estimate e = filter.update(row.pose);
    // A goal index is -1 until the filter has one (a pose it had to ignore): null, never owner[-1].
    const auto object_of = [&](Index g) -> nlohmann::json {
      if (g < 0 || static_cast<std::size_t>(g) >= owner.size()) return nullptr;
      return run.scene().objects[static_cast<std::size_t>(owner[static_cast<std::size_t>(g)].first)].id;
    };
    const auto grasp_of = [&](Index g) -> nlohmann::json {
      if (g < 0 || static_cast<std::size_t>(g) >= owner.size()) return nullptr;
      return owner[static_cast<std::size_t>(g)].second;
    };
    nlohmann::json j;
    j["t"] = row.t;
    j["object"] = object_of(e.goal);
    j["grasp"] = grasp_of(e.goal);
    j["confidence"] = number_or_null(e.confidence);
    j["nearest"] = {{"object", object_of(e.nearest)}, {"grasp", grasp_of(e.nearest)}};
    print_json(j);
  }
  return 0;
}

int run_render_scenes(const RenderOptions& o) {
  sim::TableSceneParams p;
  p.families = o.families;
  if (o.artefacts) {
    p.noise = sim::KinectNoise::with_artefacts();
    p.varied_materials = true;  // dark and shiny objects, for the material dropouts
  }
  for (const auto& name : p.families)
    if (sim::find_object_family(name) < 0) throw CommandError{"--family: unknown family '" + name + "'"};
  if (o.objects) {
    const std::vector<double> mm = parse_numbers(*o.objects, 2, "--objects");
    if (!(mm[0] >= 1 && mm[1] >= mm[0] && mm[1] <= 12)) throw CommandError{"--objects: expected a,b with 1 <= a <= b <= 12"};
    p.min_objects = static_cast<int>(mm[0]);
    p.max_objects = static_cast<int>(mm[1]);
  }
  make_dir(o.out_dir);
  sim::Rng rng(o.seed);
  nlohmann::json truth = nlohmann::json::array();
  Progress progress("rendering scenes");
  for (int k = 0; k < o.count; ++k) {
    const std::uint64_t seed = rng.next();
    sim::TableScene s;
    const Status st = sim::make_table_scene(seed, p, s);
    progress.update(k + 1, o.count);
    if (st != Status::ok) throw CommandError{"scene " + std::to_string(k) + ": " + to_string(st)};
    const std::string path = join(o.out_dir, "scene_" + std::to_string(k) + ".pcd");
    const Matrix3Xf pts = s.frame.points.cast<float>();
    const io::Cloud cloud = io::make_cloud(make_point_span(pts), static_cast<std::uint32_t>(s.frame.width),
                                           static_cast<std::uint32_t>(s.frame.height));
    if (const io::IoResult r = io::write_pcd(path, cloud, io::Encoding::binary_compressed); !r) throw CommandError{r.message};
    const Eigen::Isometry3d T_cw = s.T_world_camera.inverse();
    const Eigen::Vector3d n = T_cw.linear() * Eigen::Vector3d::UnitZ();
    nlohmann::json t;
    t["file"] = path;
    t["seed"] = seed;
    const Eigen::Quaterniond qc(s.T_world_camera.linear());
    t["camera_in_world"] = {{"position", vec(s.T_world_camera.translation())}, {"orientation", quat(qc)}};
    t["plane"] = {n.x(), n.y(), n.z(), -n.dot(T_cw.translation())};
    nlohmann::json objs = nlohmann::json::array();
    for (const auto& ob : s.objects) {
      nlohmann::json jo;
      jo["family"] = sim::object_families()[static_cast<std::size_t>(ob.family)].name;
      jo["class"] = to_string(ob.cls);
      jo["center"] = vec(T_cw * ob.center);
      const Eigen::Matrix3d axes = T_cw.linear() * ob.axes;
      jo["axes"] = {vec(axes.col(0)), vec(axes.col(1)), vec(axes.col(2))};
      jo["orientation"] = quat(Eigen::Quaterniond(axes));
      jo["dimensions"] = vec(ob.dimensions);
      if (ob.cls != PrimitiveClass::box) jo["radius"] = ob.radius;
      jo["visible_points"] = ob.visible_points;
      objs.push_back(jo);
    }
    t["objects"] = objs;
    truth.push_back(t);
  }
  write_truth(o.out_dir, truth, "scenes");
  return 0;
}

}  // namespace surfgrasp::cli
