// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: 2026 surfgrasp contributors
// The `surfgrasp` command-line tool: JSON on stdout, errors on stderr with a non-zero exit.

#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <exception>
#include <functional>
#include <iostream>
#include <new>
#include <vector>

#include "commands.hpp"
#include "util.hpp"
#include "surfgrasp/version.hpp"

using namespace surfgrasp::cli;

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

// --threads of a command whose per-point stages may run on threads (the same output either way).
void add_threads_option(CLI::App* cmd, int& threads, const std::string& what) {
  cmd->add_option("--threads", threads, what + " on N threads (default 1; 0: every core); the same output")
      ->check(CLI::Range(0, 64));
}

void add_descriptor_options(CLI::App* cmd, DescriptorOptions& d) {
  cmd->add_option("--voxel", d.voxel, "voxel edge (m, default 0.025)")->check(positive_finite());
  cmd->add_option("--radius", d.radius, "per-voxel RSD / curvature radius (m, default 0.025)")
      ->check(positive_finite());
  cmd->add_option("--normals-radius", d.normals_radius, "normals neighbourhood radius (m, default 0.02)")
      ->check(positive_finite());
  cmd->add_option("--rsd-method", d.rsd_method, "exact (default) or pcl")->check(CLI::IsMember({"exact", "pcl"}));
}


// Each subcommand's options and help, registered on `app`.
CLI::App* add_features(CLI::App& app, FeaturesOptions& o) {
  CLI::App* cmd = app.add_subcommand(
      "features", "normals, RSD and principal curvatures of every point (JSON summary, CSV rows)");
  add_units_option(cmd);
  cmd->add_option("CLOUD", o.cloud,
                       "PCD or PLY file (default: a built-in simulated Kinect frame)");
  auto* k = cmd->add_option("--k", o.k, "normals from the k nearest neighbours (default 30)")
                ->check(CLI::Range(3, 100000));
  cmd->add_option("--radius", o.radius, "normals from all neighbours within R metres")
      ->check(positive_finite())
      ->excludes(k);
  cmd->add_option("--viewpoint", o.viewpoint, "x,y,z the normals face (default 0,0,0)");
  cmd->add_option("--rsd-radius", o.rsd_radius, "RSD neighbourhood radius (m, default 0.02)")
      ->check(positive_finite());
  cmd->add_option("--plane-radius", o.plane_radius, "RSD plane cap (m, default 0.2)")
      ->check(positive_finite());
  cmd->add_option("--rsd-method", o.rsd_method, "exact (default) or pcl")
      ->check(CLI::IsMember({"exact", "pcl"}));
  cmd->add_option("--rsd-subdivisions", o.rsd_subdivisions, "pcl RSD distance bins (default 5)")
      ->check(CLI::Range(1, 64));
  auto* pck = cmd->add_option("--pc-k", o.pc_k, "principal curvatures from k nearest")
                  ->check(CLI::Range(3, 100000));
  cmd->add_option("--pc-radius", o.pc_radius, "principal curvatures within R (m, default 0.02)")
      ->check(positive_finite())
      ->excludes(pck);
  cmd->add_option("--max-neighbors", o.max_neighbors, "cap of each radius search (default 4096)")
      ->check(CLI::Range(3, 1000000));
  cmd->add_option("--out", o.out, "CSV x,y,z,nx,ny,nz,curvature,r_min,r_max,pc1,pc2");
  add_threads_option(cmd, o.threads, "normals, RSD and curvatures");
  return cmd;
}

CLI::App* add_clusters(CLI::App& app, ClustersOptions& o) {
  CLI::App* cmd = app.add_subcommand("clusters", "Euclidean clusters, largest first");
  add_units_option(cmd);
  cmd->add_option("CLOUD", o.cloud, "PCD or PLY file")->required();
  cmd->add_option("--tolerance", o.tolerance, "largest gap inside a cluster (m)")
      ->required()
      ->check(positive_finite());
  cmd->add_option("--min-size", o.min_size, "smallest cluster kept (default 1)")
      ->check(CLI::NonNegativeNumber);
  cmd->add_option("--max-size", o.max_size, "largest cluster kept (default unlimited)")
      ->check(CLI::NonNegativeNumber);
  return cmd;
}

CLI::App* add_describe(CLI::App& app, DescribeOptions& o) {
  CLI::App* cmd = app.add_subcommand("describe", "the global descriptor (GRSD or GPCSD) of one object cluster");
  add_units_option(cmd);
  cmd->add_option("CLUSTER", o.cluster, "PCD or PLY file of one object")->required();
  cmd->add_option("--descriptor", o.descriptor, "grsd (default) or gpcsd")
      ->check(CLI::IsMember({"grsd", "gpcsd"}));
  add_descriptor_options(cmd, o.d);
  return cmd;
}

CLI::App* add_classify(CLI::App& app, ClassifyOptions& o) {
  CLI::App* cmd = app.add_subcommand("classify", "box / cylinder / sphere of each cluster file (one JSON line each)");
  add_units_option(cmd);
  cmd->add_option("CLUSTER", o.clusters, "PCD or PLY files, one object each")->required();
  cmd->add_option("--descriptor", o.descriptor, "grsd (default) or gpcsd")
      ->check(CLI::IsMember({"grsd", "gpcsd"}));
  cmd->add_option("--model", o.model, "model file (default: the built-in model of the descriptor)");
  return cmd;
}

CLI::App* add_train(CLI::App& app, TrainOptions& o) {
  CLI::App* cmd = app.add_subcommand("train", "train the MLP on simulated objects; reproduces models/*.txt");
  cmd->add_option("--descriptor", o.descriptor, "grsd, gpcsd or both (default)")
      ->check(CLI::IsMember({"grsd", "gpcsd", "both"}));
  cmd->add_option("--objects", o.objects, "procedural objects per family (default 24)")->check(CLI::Range(1, 100000));
  cmd->add_option("--views", o.views, "captures per procedural object (default 4)")->check(CLI::Range(1, 1000));
  cmd->add_option("--meshes", o.meshes, "also the scanned objects of this folder (labels.json + OBJ files)");
  cmd->add_option("--mesh-views", o.mesh_views, "captures per scanned object (default 9)")->check(CLI::Range(1, 1000));
  cmd->add_option("--threads", o.threads, "capture threads (default 0: every core; the data do not depend on it)")
      ->check(CLI::Range(0, 64));
  cmd->add_option("--seed", o.seed, "seed of the data and the training (default 1)")->check(kSeed);
  cmd->add_option("--out-dir", o.out_dir, "where the models go (default models)");
  cmd->add_option("--report", o.report, "write the classification report (markdown) here");
  cmd->add_option("--png-dir", o.png_dir, "confusion-matrix PNGs (default: the report's folder)");
  add_descriptor_options(cmd, o.d);
  return cmd;
}

CLI::App* add_render(CLI::App& app, RenderOptions& o) {
  CLI::App* cmd = app.add_subcommand("render", "simulated Kinect captures of household objects on a table, to PCD");
  cmd->add_option("--family", o.families, "object families (default: all)");
  cmd->add_option("--count", o.count, "captures per family (default 1)")->check(CLI::Range(1, 1000000));
  cmd->add_option("--distance", o.distance, "camera to object (m, default 1.25)")->check(finite_range(0.6, 3.5));
  cmd->add_option("--elevation", o.elevation, "camera elevation (rad, default random in [0.35, 1.05])")
      ->check(finite_range(0.0, 1.57));
  cmd->add_option("--azimuth", o.azimuth, "camera azimuth (rad, default random)")->check(finite_range(-1e3, 1e3));
  cmd->add_option("--seed", o.seed, "seed (default 1)")->check(kSeed);
  cmd->add_option("--out-dir", o.out_dir, "output folder (PCD per capture + truth.json)")->required();
  cmd->add_flag("--scene", o.scene, "table-top scenes of 3-6 objects (organized 640x480 frames) instead of single objects");
  cmd->add_option("--objects", o.objects, "scenes: a,b objects per scene (default 3,6)");
  cmd->add_flag("--artefacts", o.artefacts,
                   "also the real sensor's artefacts: projector shadows, grazing, dark and specular dropouts, flying pixels, ragged edges (scenes: with dark and shiny objects)");
  return cmd;
}

CLI::App* add_scene(CLI::App& app, SceneOptions& o) {
  CLI::App* cmd = app.add_subcommand("scene", "a table-top frame: support plane, objects, classes, primitives, poses");
  add_units_option(cmd);
  cmd->add_option("SCENE", o.scene, "PCD or PLY file (a sensor frame)")->required();
  cmd->add_option("--arm", o.arm, "jaco2 (default) or ur5")->check(CLI::IsMember({"jaco2", "ur5"}));
  cmd->add_option("--camera-pose", o.camera_pose, "x,y,z,qw,qx,qy,qz: the sensor in the arm's base frame");
  cmd->add_option("--up", o.up, "x,y,z: rough up in the cloud's frame (default: a sensor pitched 35 deg down)");
  cmd->add_option("--descriptor", o.descriptor, "grsd (default) or gpcsd")
                 ->check(CLI::IsMember({"grsd", "gpcsd"}));
  cmd->add_option("--model", o.model, "model file (default: the built-in model of the descriptor)");
  cmd->add_option("--seed", o.seed, "RANSAC seed (default 1)")->check(kSeed);
  cmd->add_option("--png", o.png, "write a picture of the scene seen from the sensor");
  cmd->add_option("--ply", o.ply, "write the scene in 3-D: points, primitives, grippers, the table (a PLY mesh)");
  cmd->add_option("--tolerance", o.tolerance, "largest gap inside an object (m, default 0.02)")->check(positive_finite());
  cmd->add_option("--clusters", o.clusters, "organized clouds: grid (default) or kdtree neighbours")
      ->check(CLI::IsMember({"grid", "kdtree"}));
  cmd->add_option("--grid-window", o.grid_window, "grid clusters: neighbours up to this many pixels away (default 2)")
      ->check(CLI::Range(1, 32));
  cmd->add_option("--normal-stride", o.normal_stride,
                    "normals on the grid: every Nth pixel's neighbourhood only, the others take the nearest one's "
                    "(faster, approximate; default 1: exact)")
      ->check(CLI::Range(1, 8));
  add_threads_option(cmd, o.threads, "each object's normals");
  return cmd;
}

CLI::App* add_intent(CLI::App& app, IntentOptions& o) {
  CLI::App* cmd = app.add_subcommand("intent", "shared control: which grasp the operator is heading for, per pose");
  add_units_option(cmd);
  cmd->add_option("SCENE", o.scene.scene, "PCD or PLY file (a sensor frame)")->required();
  cmd->add_option("--trajectory", o.trajectory, "CSV t,x,y,z,qw,qx,qy,qz of the end effector (cloud frame)")
      ->required();
  cmd->add_option("--arm", o.scene.arm, "jaco2 (default) or ur5")->check(CLI::IsMember({"jaco2", "ur5"}));
  cmd->add_option("--camera-pose", o.scene.camera_pose, "x,y,z,qw,qx,qy,qz: the sensor in the arm's base frame");
  cmd->add_option("--up", o.scene.up, "x,y,z: rough up in the cloud's frame");
  cmd->add_option("--seed", o.scene.seed, "RANSAC seed (default 1)")->check(kSeed);
  return cmd;
}

CLI::App* add_fit(CLI::App& app, FitOptions& o) {
  CLI::App* cmd = app.add_subcommand("fit", "RANSAC + Levenberg-Marquardt fit of one primitive to a cluster");
  add_units_option(cmd);
  cmd->add_option("CLUSTER", o.cluster, "PCD or PLY file")->required();
  cmd->add_option("--model", o.model, "plane, sphere, cylinder or box")
      ->required()
      ->check(CLI::IsMember({"plane", "sphere", "cylinder", "box"}));
  cmd->add_option("--plane", o.plane, "box: a,b,c,d of the support (n.p + d = 0, n up; default: from the cluster)");
  cmd->add_option("--threshold", o.threshold, "inlier distance (m; default 0.01 plane, 0.005 sphere/cylinder)")
      ->check(positive_finite());
  cmd->add_option("--radius-limits", o.radius_limits, "a,b: radius bounds (m), kept in the refinement too");
  cmd->add_option("--seed", o.seed, "RANSAC seed (default 1)")->check(kSeed);
  cmd->add_option("--normals-radius", o.normals_radius, "cylinder: normals radius (m, default 0.02)")
      ->check(positive_finite());
  return cmd;
}

CLI::App* add_demo(CLI::App& app, DemoOptions& o) {
  CLI::App* cmd = app.add_subcommand("demo", "the whole pipeline on a built-in simulated table top: a summary and a picture");
  cmd->add_option("--arm", o.arm, "jaco2 (default) or ur5")->check(CLI::IsMember({"jaco2", "ur5"}));
  cmd->add_option("--seed", o.seed, "which simulated table top (default 5)")->check(kSeed);
  cmd->add_option("--png", o.png, "the picture (default surfgrasp_demo.png; '' for none)");
  cmd->add_option("--ply", o.ply, "also write the scene in 3-D (a PLY mesh of points, primitives, grippers)");
  add_threads_option(cmd, o.threads, "each object's normals");
  return cmd;
}

// One subcommand: its CLI11 node and what runs when it is the one parsed.
struct Command {
  CLI::App* app;
  std::function<int()> run;
};

// Run the parsed command. Nothing escapes: every error is one line on stderr and a non-zero
// exit, never an abort.
int run_parsed(const std::vector<Command>& commands) {
  try {
    for (const Command& c : commands)
      if (c.app->parsed()) return c.run();
    return 2;
  } catch (const CommandError& e) {
    std::fprintf(stderr, "surfgrasp: %s\n", e.message.c_str());
  } catch (const std::bad_alloc&) {
    std::fputs("surfgrasp: out of memory\n", stderr);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "surfgrasp: internal error: %s\n", e.what());
  } catch (...) {
    std::fputs("surfgrasp: internal error\n", stderr);
  }
  return 1;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"surfgrasp: surface geometry of point clouds for grasping"};
  app.require_subcommand(1);
  app.set_version_flag("--version", SURFGRASP_VERSION_STRING);
  FeaturesOptions fo;
  ClustersOptions co;
  DescribeOptions dso;
  ClassifyOptions clo;
  TrainOptions to;
  RenderOptions ro;
  SceneOptions so;
  IntentOptions io;
  FitOptions fio;
  DemoOptions dmo;
  CLI::App* scene = nullptr;
  const std::vector<Command> commands = {  // in the order of --help
      {add_features(app, fo), [&] { return run_features(fo); }},
      {add_clusters(app, co), [&] { return run_clusters(co); }},
      {add_describe(app, dso), [&] { return run_describe(dso); }},
      {add_classify(app, clo), [&] { return run_classify(clo); }},
      {add_train(app, to), [&] { return run_train(to); }},
      {add_render(app, ro), [&] { return ro.scene ? run_render_scenes(ro) : run_render(ro); }},
      {scene = add_scene(app, so), [&] {
         so.descriptor_given = scene->get_option("--descriptor")->count() > 0;
         return run_scene(so);
       }},
      {add_intent(app, io), [&] { return run_intent(io); }},
      {add_fit(app, fio), [&] { return run_fit(fio); }},
      {add_demo(app, dmo), [&] { return run_demo(dmo); }},
  };
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e);
  }
  int rc = run_parsed(commands);
  // What was printed must have reached its file: a full disk or a closed pipe is a failure.
  if (!finish_stdout() && rc == 0) rc = 1;
  return rc;
}
