// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: 2026 surfgrasp contributors
// The `surfgrasp` command-line tool: JSON on stdout, errors on stderr with a non-zero exit.

#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <exception>
#include <iostream>
#include <new>

#include "commands.hpp"
#include "util.hpp"
#include "surfgrasp/version.hpp"

namespace {

// CLI11's number checks compare, and NaN fails every comparison, so `--radius nan` passed them.
// These parse the value themselves and take finite numbers only; CLI11 names the option.
bool parse_finite(const std::string& s, double& v) {
  char* end = nullptr;
  v = std::strtod(s.c_str(), &end);
  return !s.empty() && end == s.c_str() + s.size() && std::isfinite(v);
}
CLI::Validator positive_finite() {
  return CLI::Validator(
      [](std::string& s) {
        double v;
        return parse_finite(s, v) && v > 0.0 ? std::string() : "expected a finite number > 0, got '" + s + "'";
      },
      "POSITIVE");
}
CLI::Validator finite_range(double lo, double hi) {
  return CLI::Validator(
      [lo, hi](std::string& s) {
        double v;
        if (parse_finite(s, v) && v >= lo && v <= hi) return std::string();
        return "expected a finite number in [" + CLI::detail::to_string(lo) + ", " + CLI::detail::to_string(hi) +
               "], got '" + s + "'";
      },
      "RANGE");
}
// A seed is a non-negative integer: "-1" would wrap around to 2^64 - 1.
const CLI::Validator kSeed = CLI::Validator(
    [](std::string& s) {
      return !s.empty() && s.find_first_not_of("0123456789") == std::string::npos
                 ? std::string()
                 : "expected a non-negative integer, got '" + s + "'";
    },
    "SEED");

// Flush and close stdout; false (after a message on stderr) when anything written was lost.
bool finish_stdout() {
  std::cout.flush();
  const bool ok = std::cout.good() && std::fflush(stdout) == 0 && std::ferror(stdout) == 0;
  const int err = errno;
  const bool closed = std::fclose(stdout) == 0;
  if (ok && closed) return true;
  std::fprintf(stderr, "surfgrasp: stdout: write failed: %s\n", std::strerror(ok ? errno : err));
  return false;
}

// --units of a command that reads clouds (util.hpp: input_units()).
void add_units_option(CLI::App* cmd) {
  cmd->add_option_function<std::string>(
         "--units", [](const std::string& u) { surfgrasp::cli::input_units() = u; },
         "the clouds' length unit, converted to metres: m, cm or mm (default: refuse a cloud that is clearly not "
         "in metres)")
      ->check(CLI::IsMember({"m", "cm", "mm"}));
}

void add_descriptor_options(CLI::App* cmd, surfgrasp::cli::DescriptorOptions& d) {
  cmd->add_option("--voxel", d.voxel, "voxel edge (m, default 0.025)")->check(positive_finite());
  cmd->add_option("--radius", d.radius, "per-voxel RSD / curvature radius (m, default 0.025)")
      ->check(positive_finite());
  cmd->add_option("--normals-radius", d.normals_radius, "normals neighbourhood radius (m, default 0.02)")
      ->check(positive_finite());
  cmd->add_option("--rsd-method", d.rsd_method, "exact (default) or pcl")->check(CLI::IsMember({"exact", "pcl"}));
}

}  // namespace

int main(int argc, char** argv) {
  using namespace surfgrasp::cli;
  CLI::App app{"surfgrasp: surface geometry of point clouds for grasping"};
  app.require_subcommand(1);
  app.set_version_flag("--version", SURFGRASP_VERSION_STRING);

  FeaturesOptions fo;
  auto* features = app.add_subcommand(
      "features", "normals, RSD and principal curvatures of every point (JSON summary, CSV rows)");
  add_units_option(features);
  features->add_option("CLOUD", fo.cloud,
                       "PCD or PLY file (default: a built-in simulated Kinect frame)");
  auto* k = features->add_option("--k", fo.k, "normals from the k nearest neighbours (default 30)")
                ->check(CLI::Range(3, 100000));
  features->add_option("--radius", fo.radius, "normals from all neighbours within R metres")
      ->check(positive_finite())
      ->excludes(k);
  features->add_option("--viewpoint", fo.viewpoint, "x,y,z the normals face (default 0,0,0)");
  features->add_option("--rsd-radius", fo.rsd_radius, "RSD neighbourhood radius (m, default 0.02)")
      ->check(positive_finite());
  features->add_option("--plane-radius", fo.plane_radius, "RSD plane cap (m, default 0.2)")
      ->check(positive_finite());
  features->add_option("--rsd-method", fo.rsd_method, "exact (default) or pcl")
      ->check(CLI::IsMember({"exact", "pcl"}));
  features->add_option("--rsd-subdivisions", fo.rsd_subdivisions, "pcl RSD distance bins (default 5)")
      ->check(CLI::Range(1, 64));
  auto* pck = features->add_option("--pc-k", fo.pc_k, "principal curvatures from k nearest")
                  ->check(CLI::Range(3, 100000));
  features->add_option("--pc-radius", fo.pc_radius, "principal curvatures within R (m, default 0.02)")
      ->check(positive_finite())
      ->excludes(pck);
  features->add_option("--max-neighbors", fo.max_neighbors, "cap of each radius search (default 4096)")
      ->check(CLI::Range(3, 1000000));
  features->add_option("--out", fo.out, "CSV x,y,z,nx,ny,nz,curvature,r_min,r_max,pc1,pc2");

  ClustersOptions co;
  auto* clusters = app.add_subcommand("clusters", "Euclidean clusters, largest first");
  add_units_option(clusters);
  clusters->add_option("CLOUD", co.cloud, "PCD or PLY file")->required();
  clusters->add_option("--tolerance", co.tolerance, "largest gap inside a cluster (m)")
      ->required()
      ->check(positive_finite());
  clusters->add_option("--min-size", co.min_size, "smallest cluster kept (default 1)")
      ->check(CLI::NonNegativeNumber);
  clusters->add_option("--max-size", co.max_size, "largest cluster kept (default unlimited)")
      ->check(CLI::NonNegativeNumber);

  DescribeOptions dso;
  auto* describe = app.add_subcommand("describe", "the global descriptor (GRSD or GPCSD) of one object cluster");
  add_units_option(describe);
  describe->add_option("CLUSTER", dso.cluster, "PCD or PLY file of one object")->required();
  describe->add_option("--descriptor", dso.descriptor, "grsd (default) or gpcsd")
      ->check(CLI::IsMember({"grsd", "gpcsd"}));
  add_descriptor_options(describe, dso.d);

  ClassifyOptions clo;
  auto* classify = app.add_subcommand("classify", "box / cylinder / sphere of each cluster file (one JSON line each)");
  add_units_option(classify);
  classify->add_option("CLUSTER", clo.clusters, "PCD or PLY files, one object each")->required();
  classify->add_option("--descriptor", clo.descriptor, "grsd (default) or gpcsd")
      ->check(CLI::IsMember({"grsd", "gpcsd"}));
  classify->add_option("--model", clo.model, "model file (default: the built-in model of the descriptor)");

  TrainOptions to;
  auto* train = app.add_subcommand("train", "train the MLP on simulated objects; reproduces models/*.txt");
  train->add_option("--descriptor", to.descriptor, "grsd, gpcsd or both (default)")
      ->check(CLI::IsMember({"grsd", "gpcsd", "both"}));
  train->add_option("--objects", to.objects, "procedural objects per family (default 24)")->check(CLI::Range(1, 100000));
  train->add_option("--views", to.views, "captures per procedural object (default 4)")->check(CLI::Range(1, 1000));
  train->add_option("--meshes", to.meshes, "also the scanned objects of this folder (labels.json + OBJ files)");
  train->add_option("--mesh-views", to.mesh_views, "captures per scanned object (default 9)")->check(CLI::Range(1, 1000));
  train->add_option("--threads", to.threads, "capture threads (default 0: every core; the data do not depend on it)")
      ->check(CLI::Range(0, 64));
  train->add_option("--seed", to.seed, "seed of the data and the training (default 1)")->check(kSeed);
  train->add_option("--out-dir", to.out_dir, "where the models go (default models)");
  train->add_option("--report", to.report, "write the classification report (markdown) here");
  train->add_option("--png-dir", to.png_dir, "confusion-matrix PNGs (default: the report's folder)");
  add_descriptor_options(train, to.d);

  RenderOptions ro;
  auto* render = app.add_subcommand("render", "simulated Kinect captures of household objects on a table, to PCD");
  render->add_option("--family", ro.families, "object families (default: all)");
  render->add_option("--count", ro.count, "captures per family (default 1)")->check(CLI::Range(1, 1000000));
  render->add_option("--distance", ro.distance, "camera to object (m, default 1.25)")->check(finite_range(0.6, 3.5));
  render->add_option("--elevation", ro.elevation, "camera elevation (rad, default random in [0.35, 1.05])")
      ->check(finite_range(0.0, 1.57));
  render->add_option("--azimuth", ro.azimuth, "camera azimuth (rad, default random)")->check(finite_range(-1e3, 1e3));
  render->add_option("--seed", ro.seed, "seed (default 1)")->check(kSeed);
  render->add_option("--out-dir", ro.out_dir, "output folder (PCD per capture + truth.json)")->required();
  render->add_flag("--scene", ro.scene, "table-top scenes of 3-6 objects (organized 640x480 frames) instead of single objects");
  render->add_option("--objects", ro.objects, "scenes: a,b objects per scene (default 3,6)");
  render->add_flag("--artefacts", ro.artefacts,
                   "also the real sensor's artefacts: projector shadows, grazing, dark and specular dropouts, flying pixels, ragged edges (scenes: with dark and shiny objects)");

  SceneOptions so;
  auto* scene = app.add_subcommand("scene", "a table-top frame: support plane, objects, classes, primitives, poses");
  add_units_option(scene);
  scene->add_option("SCENE", so.scene, "PCD or PLY file (a sensor frame)")->required();
  scene->add_option("--arm", so.arm, "jaco2 (default) or ur5")->check(CLI::IsMember({"jaco2", "ur5"}));
  scene->add_option("--camera-pose", so.camera_pose, "x,y,z,qw,qx,qy,qz: the sensor in the arm's base frame");
  scene->add_option("--up", so.up, "x,y,z: rough up in the cloud's frame (default: a sensor pitched 35 deg down)");
  auto* sd = scene->add_option("--descriptor", so.descriptor, "grsd (default) or gpcsd")
                 ->check(CLI::IsMember({"grsd", "gpcsd"}));
  scene->add_option("--model", so.model, "model file (default: the built-in model of the descriptor)");
  scene->add_option("--seed", so.seed, "RANSAC seed (default 1)")->check(kSeed);
  scene->add_option("--png", so.png, "write a picture of the scene seen from the sensor");
  scene->add_option("--tolerance", so.tolerance, "largest gap inside an object (m, default 0.02)")->check(positive_finite());
  scene->add_option("--clusters", so.clusters, "organized clouds: grid (default) or kdtree neighbours")
      ->check(CLI::IsMember({"grid", "kdtree"}));
  scene->add_option("--grid-window", so.grid_window, "grid clusters: neighbours up to this many pixels away (default 2)")
      ->check(CLI::Range(1, 32));
  scene->add_option("--normal-stride", so.normal_stride,
                    "normals on the grid: every Nth pixel's neighbourhood only, the others take the nearest one's "
                    "(faster, approximate; default 1: exact)")
      ->check(CLI::Range(1, 8));

  IntentOptions io_;
  auto* intent = app.add_subcommand("intent", "shared control: which grasp the operator is heading for, per pose");
  add_units_option(intent);
  intent->add_option("SCENE", io_.scene.scene, "PCD or PLY file (a sensor frame)")->required();
  intent->add_option("--trajectory", io_.trajectory, "CSV t,x,y,z,qw,qx,qy,qz of the end effector (cloud frame)")
      ->required();
  intent->add_option("--arm", io_.scene.arm, "jaco2 (default) or ur5")->check(CLI::IsMember({"jaco2", "ur5"}));
  intent->add_option("--camera-pose", io_.scene.camera_pose, "x,y,z,qw,qx,qy,qz: the sensor in the arm's base frame");
  intent->add_option("--up", io_.scene.up, "x,y,z: rough up in the cloud's frame");
  intent->add_option("--seed", io_.scene.seed, "RANSAC seed (default 1)")->check(kSeed);

  FitOptions fio;
  auto* fit = app.add_subcommand("fit", "RANSAC + Levenberg-Marquardt fit of one primitive to a cluster");
  add_units_option(fit);
  fit->add_option("CLUSTER", fio.cluster, "PCD or PLY file")->required();
  fit->add_option("--model", fio.model, "plane, sphere, cylinder or box")
      ->required()
      ->check(CLI::IsMember({"plane", "sphere", "cylinder", "box"}));
  fit->add_option("--plane", fio.plane, "box: a,b,c,d of the support (n.p + d = 0, n up; default: from the cluster)");
  fit->add_option("--threshold", fio.threshold, "inlier distance (m; default 0.01 plane, 0.005 sphere/cylinder)")
      ->check(positive_finite());
  fit->add_option("--radius-limits", fio.radius_limits, "a,b: radius bounds (m), kept in the refinement too");
  fit->add_option("--seed", fio.seed, "RANSAC seed (default 1)")->check(kSeed);
  fit->add_option("--normals-radius", fio.normals_radius, "cylinder: normals radius (m, default 0.02)")
      ->check(positive_finite());

  DemoOptions dmo;
  auto* demo = app.add_subcommand("demo", "the whole pipeline on a built-in simulated table top: a summary and a picture");
  demo->add_option("--arm", dmo.arm, "jaco2 (default) or ur5")->check(CLI::IsMember({"jaco2", "ur5"}));
  demo->add_option("--seed", dmo.seed, "which simulated table top (default 5)")->check(kSeed);
  demo->add_option("--png", dmo.png, "the picture (default surfgrasp_demo.png; '' for none)");

  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e);
  }
  // Nothing escapes: every error is one line on stderr and a non-zero exit, never an abort.
  int rc = 2;
  try {
    if (features->parsed()) rc = run_features(fo);
    else if (clusters->parsed()) rc = run_clusters(co);
    else if (describe->parsed()) rc = run_describe(dso);
    else if (classify->parsed()) rc = run_classify(clo);
    else if (train->parsed()) rc = run_train(to);
    else if (render->parsed()) rc = ro.scene ? run_render_scenes(ro) : run_render(ro);
    else if (intent->parsed()) rc = run_intent(io_);
    else if (scene->parsed()) {
      so.descriptor_given = sd->count() > 0;
      rc = run_scene(so);
    } else if (fit->parsed()) rc = run_fit(fio);
    else if (demo->parsed()) rc = run_demo(dmo);
  } catch (const CommandError& e) {
    std::fprintf(stderr, "surfgrasp: %s\n", e.message.c_str());
    rc = 1;
  } catch (const std::bad_alloc&) {
    std::fputs("surfgrasp: out of memory\n", stderr);
    rc = 1;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "surfgrasp: internal error: %s\n", e.what());
    rc = 1;
  } catch (...) {
    std::fputs("surfgrasp: internal error\n", stderr);
    rc = 1;
  }
  // What was printed must have reached its file: a full disk or a closed pipe is a failure.
  if (!finish_stdout() && rc == 0) rc = 1;
  return rc;
}
