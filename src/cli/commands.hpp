// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: 2026 surfgrasp contributors
#pragma once
// The subcommands of the `surfgrasp` tool (DESIGN.md's command-line contract).

#include <optional>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>

#include "surfgrasp/io/cloud.hpp"

namespace surfgrasp::cli {

/// Options of `surfgrasp features`.
struct FeaturesOptions {
  std::string cloud;                 ///< input file; empty: the built-in simulated scene
  std::optional<int> k;              ///< normals: k nearest (default 30 when no radius)
  std::optional<double> radius;      ///< normals: radius (m)
  std::string viewpoint = "0,0,0";   ///< normals face this point
  double rsd_radius = 0.02;          ///< RSD neighbourhood radius (m)
  double plane_radius = 0.2;         ///< RSD plane cap (m)
  std::string rsd_method = "exact";  ///< exact | pcl
  int rsd_subdivisions = 5;          ///< pcl RSD distance bins
  std::optional<int> pc_k;           ///< principal curvatures: k nearest
  std::optional<double> pc_radius;   ///< principal curvatures: radius (m, default 0.02)
  std::string out;                   ///< CSV output path
  int max_neighbors = 4096;          ///< cap of every radius search
  int threads = 1;                   ///< the per-point stages' threads (0: every core); the same results
};

/// Options of `surfgrasp clusters`.
struct ClustersOptions {
  std::string cloud;
  double tolerance = 0.0;
  int min_size = 1;
  int max_size = 2147483647;
};

/// Descriptor options shared by `describe`, `classify` and `train`.
struct DescriptorOptions {
  std::optional<double> voxel, radius, normals_radius;
  std::optional<std::string> rsd_method;
};

/// Options of `surfgrasp describe`.
struct DescribeOptions {
  std::string cluster;
  std::string descriptor = "grsd";
  DescriptorOptions d;
};

/// Options of `surfgrasp classify`.
struct ClassifyOptions {
  std::vector<std::string> clusters;
  std::optional<std::string> descriptor;
  std::string model;  ///< empty: the built-in model
};

/// Options of `surfgrasp train`.
struct TrainOptions {
  std::string descriptor = "both";  ///< grsd | gpcsd | both
  int objects = 24;                 ///< procedural objects per family
  int views = 4;                    ///< captures per procedural object
  std::string meshes;               ///< scanned catalogue folder (labels.json + OBJ); empty: none
  int mesh_views = 9;               ///< captures per scanned object (upright, lying, tilted in turn)
  int threads = 0;                  ///< capture threads (0: every core); the data do not depend on it
  std::uint64_t seed = 1;
  std::string out_dir = "models";
  std::string report;               ///< markdown report path (empty: none)
  std::string png_dir;              ///< confusion-matrix PNGs (default: beside the report)
  DescriptorOptions d;
};

/// Options of `surfgrasp render`.
struct RenderOptions {
  std::vector<std::string> families;  ///< empty: every family
  int count = 1;                      ///< captures per family
  double distance = 1.25;
  std::optional<double> elevation, azimuth;  ///< default: random per capture
  std::uint64_t seed = 1;
  std::string out_dir;
  bool scene = false;                  ///< table-top scenes instead of single objects
  std::optional<std::string> objects;  ///< scenes: "a,b" objects per scene
  bool artefacts = false;              ///< the real sensor's artefacts (sim::KinectNoise::with_artefacts)
};

/// Options of `surfgrasp scene`.
struct SceneOptions {
  std::string scene;
  std::string arm = "jaco2";
  std::optional<std::string> camera_pose;  ///< x,y,z,qw,qx,qy,qz of the sensor in the arm's base frame
  std::optional<std::string> up;           ///< rough up direction in the cloud's frame
  std::string descriptor = "grsd";
  bool descriptor_given = false;
  std::string model;
  std::uint64_t seed = 1;
  std::string png;
  std::string ply;                   ///< the scene in 3-D (scene_ply.hpp)
  double tolerance = 0.02;           ///< cluster tolerance (m)
  std::string clusters = "grid";     ///< grid | kdtree (organized clouds; unorganized ones use the kd-tree)
  int grid_window = 2;
  int normal_stride = 1;
  int threads = 1;                   ///< each cluster's normals on this many threads (0: every core); the same results
};

/// Options of `surfgrasp fit`.
struct FitOptions {
  std::string cluster;
  std::string model;                         ///< plane | sphere | cylinder | box
  std::optional<std::string> plane;          ///< box: the support "a,b,c,d" (default: from the cluster)
  std::optional<double> threshold;           ///< inlier distance (m; default 0.01 plane, 0.005 else)
  std::optional<std::string> radius_limits;  ///< "a,b" (m)
  std::uint64_t seed = 1;
  double normals_radius = 0.02;              ///< cylinder: normals neighbourhood (m)
};

/// Options of `surfgrasp intent`.
struct IntentOptions {
  SceneOptions scene;
  std::string trajectory;  ///< CSV t,x,y,z,qw,qx,qy,qz (cloud frame)
};

/// Options of `surfgrasp demo`.
struct DemoOptions {
  std::string arm = "jaco2";
  std::uint64_t seed = 5;               ///< the built-in scene
  std::string png = "surfgrasp_demo.png";  ///< empty: no picture
  std::string ply;                         ///< the scene in 3-D; empty: none
  int threads = 1;                         ///< each cluster's normals on this many threads (0: every core)
};

/// Thrown by commands for a user-facing error (bad file, bad option); main prints it.
struct CommandError {
  std::string message;
};

int run_features(const FeaturesOptions& o);
int run_clusters(const ClustersOptions& o);
int run_describe(const DescribeOptions& o);
int run_classify(const ClassifyOptions& o);
int run_train(const TrainOptions& o);
int run_render(const RenderOptions& o);
int run_fit(const FitOptions& o);
int run_scene(const SceneOptions& o);
int run_render_scenes(const RenderOptions& o);
int run_intent(const IntentOptions& o);
int run_demo(const DemoOptions& o);

/// The built-in simulated table-top frame (organized 640x480, camera frame) used when no cloud
/// is given.
io::Cloud demo_cloud();

}  // namespace surfgrasp::cli
