// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: 2026 surfgrasp contributors
#pragma once
// The subcommands of the `surfgrasp` tool (DESIGN.md's command-line contract).

#include <optional>
#include <string>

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
};

/// Options of `surfgrasp clusters`.
struct ClustersOptions {
  std::string cloud;
  double tolerance = 0.0;
  int min_size = 1;
  int max_size = 2147483647;
};

/// Thrown by commands for a user-facing error (bad file, bad option); main prints it.
struct CommandError {
  std::string message;
};

int run_features(const FeaturesOptions& o);
int run_clusters(const ClustersOptions& o);

/// The built-in simulated table-top frame (organized 640x480, camera frame) used when no cloud
/// is given.
io::Cloud demo_cloud();

}  // namespace surfgrasp::cli
