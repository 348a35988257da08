// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: 2026 surfgrasp contributors
// The `surfgrasp` command-line tool: JSON on stdout, errors on stderr with a non-zero exit.

#include <cstdio>

#include "commands.hpp"
#include "surfgrasp/version.hpp"

int main(int argc, char** argv) {
  using namespace surfgrasp::cli;
  CLI::App app{"surfgrasp: surface geometry of point clouds for grasping"};
  app.require_subcommand(1);
  app.set_version_flag("--version", SURFGRASP_VERSION_STRING);

  FeaturesOptions fo;
  auto* features = app.add_subcommand(
      "features", "normals, RSD and principal curvatures of every point (JSON summary, CSV rows)");
  features->add_option("CLOUD", fo.cloud,
                       "PCD or PLY file (default: a built-in simulated Kinect frame)");
  auto* k = features->add_option("--k", fo.k, "normals from the k nearest neighbours (default 30)")
                ->check(CLI::Range(3, 100000));
  features->add_option("--radius", fo.radius, "normals from all neighbours within R metres")
      ->check(CLI::PositiveNumber)
      ->excludes(k);
  features->add_option("--viewpoint", fo.viewpoint, "x,y,z the normals face (default 0,0,0)");
  features->add_option("--rsd-radius", fo.rsd_radius, "RSD neighbourhood radius (m, default 0.02)")
      ->check(CLI::PositiveNumber);
  features->add_option("--plane-radius", fo.plane_radius, "RSD plane cap (m, default 0.2)")
      ->check(CLI::PositiveNumber);
  features->add_option("--rsd-method", fo.rsd_method, "exact (default) or pcl")
      ->check(CLI::IsMember({"exact", "pcl"}));
  features->add_option("--rsd-subdivisions", fo.rsd_subdivisions, "pcl RSD distance bins (default 5)")
      ->check(CLI::Range(1, 64));
  auto* pck = features->add_option("--pc-k", fo.pc_k, "principal curvatures from k nearest")
                  ->check(CLI::Range(3, 100000));
  features->add_option("--pc-radius", fo.pc_radius, "principal curvatures within R (m, default 0.02)")
      ->check(CLI::PositiveNumber)
      ->excludes(pck);
  features->add_option("--max-neighbors", fo.max_neighbors, "cap of each radius search (default 4096)")
      ->check(CLI::Range(3, 1000000));
  features->add_option("--out", fo.out, "CSV x,y,z,nx,ny,nz,curvature,r_min,r_max,pc1,pc2");

  ClustersOptions co;
  auto* clusters = app.add_subcommand("clusters", "Euclidean clusters, largest first");
  clusters->add_option("CLOUD", co.cloud, "PCD or PLY file")->required();
  clusters->add_option("--tolerance", co.tolerance, "largest gap inside a cluster (m)")
      ->required()
      ->check(CLI::PositiveNumber);
  clusters->add_option("--min-size", co.min_size, "smallest cluster kept (default 1)")
      ->check(CLI::NonNegativeNumber);
  clusters->add_option("--max-size", co.max_size, "largest cluster kept (default unlimited)")
      ->check(CLI::NonNegativeNumber);

  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e);
  }
  try {
    if (features->parsed()) return run_features(fo);
    if (clusters->parsed()) return run_clusters(co);
  } catch (const CommandError& e) {
    std::fprintf(stderr, "surfgrasp: %s\n", e.message.c_str());
    return 1;
  }
  return 2;
}
