// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: 2026 surfgrasp contributors
// vs_pcl: PCL 1.13 and surfgrasp side by side, stage by stage, in one process, single-threaded, on
// the same float clouds with the same parameters. Prints a Markdown table (best of N repetitions,
// wall clock); `--json FILE` also writes the rows as JSON.
//
//   vs_pcl [--sizes 10000,30000,100000,300000] [--reps 3] [--data DIR] [--no-real] [--json FILE]
//          [--stage TEXT]   (only the stages whose name contains TEXT: for profiling)
//
// Stages (each library in its ordinary configuration for the stage; see the notes column). The
// surfgrasp side runs twice: on nanoflann's kd-tree and on the cell grid (NeighborBackend::cells,
// the default index, its automatic cell edge), the same queries in the same order.
// - kd-tree build: pcl::search::KdTree::setInputCloud (FLANN) vs NeighborIndex::build.
// - kNN k=30: every point's 30 nearest, one list at a time: PCL's nearestKSearch point by point in
//   input order; surfgrasp's for_each_neighborhood (its storage order, as its estimators visit).
// - radius r=0.02: every point's neighbours within 2 cm, sorted and unsorted, the same way.
// - normals k=30: NormalEstimation vs estimate_normals + KnnSearch (search included, tree not).
// - RSD pcl r=0.02: RSDEstimation (sorted tree: it needs the nearest first) vs
//   estimate_rsd(RsdMethod::pcl) + RadiusSearch (unsorted, nearest first).
// - RSD exact r=0.02: the same PCL time vs estimate_rsd(RsdMethod::exact) (PCL has no such method).
// - curvatures r=0.02: PrincipalCurvaturesEstimation (unsorted tree: order does not matter) vs
//   estimate_principal_curvatures + RadiusSearch.
// - clusters tol=0.01: EuclideanClusterExtraction::extract (it rebuilds its tree) vs
//   NeighborIndex::build + euclidean_clusters (build included for both).
// The RSD and curvature stages use the same normals in both libraries (PCL's, copied).

#include <pcl/features/normal_3d.h>
#include <pcl/features/principal_curvatures.h>
#include <pcl/features/rsd.h>
#include <pcl/pcl_config.h>
#include <pcl/point_cloud.h>
#include <pcl/point_types.h>
#include <pcl/search/kdtree.h>
#include <pcl/segmentation/extract_clusters.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <limits>
#include <sstream>
#include <string>
#include <vector>

#include "bench_common.hpp"
#include "peers/pcl_bridge.hpp"
#include "surfgrasp/core/neighbor_index.hpp"
#include "surfgrasp/features/normals.hpp"
#include "surfgrasp/features/principal_curvature.hpp"
#include "surfgrasp/features/rsd.hpp"
#include "surfgrasp/io/cloud.hpp"
#include "surfgrasp/segment/euclidean_clusters.hpp"
#include "surfgrasp/version.hpp"

using namespace surfgrasp;
using bench::best_ms;
using peer::to_pcl;

namespace {

using PclCloud = pcl::PointCloud<pcl::PointXYZ>;
using PclNormals = pcl::PointCloud<pcl::Normal>;
using PclTree = pcl::search::KdTree<pcl::PointXYZ>;

constexpr Index kK = 30;
constexpr float kRadius = 0.02f;     // handed to PCL as double(kRadius): the same bound
constexpr float kTolerance = 0.01f;  // cluster tolerance
constexpr Index kCap = 4096;         // surfgrasp's radius cap (never reached on these clouds)
constexpr float kPlaneRadius = 0.2f;
constexpr Index kSubdivisions = 5;
constexpr float kSceneMaxZ = 1.5f;  // the mug scene: PCL's tutorial crop
constexpr double kCell = 0.0;       // the cell grid's edge: automatic

// The tree side: nanoflann, named (the default index is the cell grid).
NeighborIndexParams tree_params() {
  NeighborIndexParams p;
  p.backend = NeighborBackend::nanoflann;
  return p;
}

NeighborIndexParams cell_params() {
  NeighborIndexParams p;
  p.backend = NeighborBackend::cells;
  p.cell_size = kCell;
  return p;
}

struct Input {
  std::string name;
  Matrix3Xf pts;  // finite points only
};

struct Row {
  std::string stage;
  std::string cloud;
  Index points;
  double pcl_ms;
  double sg_ms;     // nanoflann's kd-tree
  double cells_ms;  // the cell grid (NeighborBackend::cells)
  std::string note;
};

// Results feed this, so that no timed work is optimised away.
volatile double g_sink = 0.0;

using Clock = std::chrono::steady_clock;

bool load_real(const std::string& dir,
               const std::string& file,
               float max_z,
               std::vector<Input>& out) {
  io::Cloud cloud;
  const io::IoResult r = io::read_cloud(dir + "/" + file, cloud);
  if (!r) {
    std::fprintf(stderr, "vs_pcl: skipping %s (%s)\n", file.c_str(), r.message.c_str());
    return false;
  }
  Input in;
  in.name = file;
  in.pts = peer::finite_subset(cloud.xyz<float>(), max_z);
  out.push_back(std::move(in));
  return true;
}

std::string fmt(const char* f, double v) {
  char buf[64];
  std::snprintf(buf, sizeof buf, f, v);
  return buf;
}

// Only stages whose name contains this (empty: all).
std::string g_stage_filter;

bool wanted(const char* stage) {
  return g_stage_filter.empty() || std::string(stage).find(g_stage_filter) != std::string::npos;
}

// One cloud, every stage.
void run_cloud(const Input& in, int reps, std::vector<Row>& rows) {
  const Index n = static_cast<Index>(in.pts.cols());
  const auto span = make_point_span(in.pts);
  const PclCloud::Ptr cloud = to_pcl(in.pts);
  const auto row = [&](const char* stage, double p, double s, double c, std::string note) {
    rows.push_back(Row{stage, in.name, n, p, s, c, std::move(note)});
    std::fprintf(stderr, "  %-22s %10.2f ms %10.2f ms %10.2f ms\n", stage, p, s, c);
  };
  std::fprintf(stderr, "%s (%d points)\n", in.name.c_str(), static_cast<int>(n));

  // --- kd-tree build ---------------------------------------------------------------------------
  if (wanted("kd-tree build")) {
    const double p = best_ms(reps, [&] {
      PclTree t(true);
      t.setInputCloud(cloud);
      g_sink = g_sink + static_cast<double>(t.getInputCloud()->size());
    });
    const double s = best_ms(reps, [&] {
      NeighborIndex<float> t;
      g_sink = g_sink + static_cast<double>(t.build(span, tree_params()) == Status::ok);
    });
    const double c = best_ms(reps, [&] {
      NeighborIndex<float> t;
      g_sink = g_sink + static_cast<double>(t.build(span, cell_params()) == Status::ok);
    });
    row("kd-tree build", p, s, c, "FLANN leaf 15 vs nanoflann leaf 24; cells: a grid, not a tree");
  }

  PclTree::Ptr sorted_tree(new PclTree(true));
  sorted_tree->setInputCloud(cloud);
  PclTree::Ptr unsorted_tree(new PclTree(false));
  unsorted_tree->setInputCloud(cloud);
  NeighborIndex<float> tree, cells;
  if (tree.build(span, tree_params()) != Status::ok || cells.build(span, cell_params()) != Status::ok) {
    std::fprintf(stderr, "vs_pcl: kd-tree build failed on %s\n", in.name.c_str());
    return;
  }
  // The surfgrasp side of a stage, timed on the default tree and on the cell grid.
  const auto both = [&](auto&& body) {
    return std::pair<double, double>{best_ms(reps, [&] { body(tree); }),
                                     best_ms(reps, [&] { body(cells); })};
  };

  // --- neighbour searches, one list at a time ----------------------------------------------------
  pcl::Indices idx;
  std::vector<float> d2;
  std::vector<Neighbor<float>> buf(static_cast<std::size_t>(kCap));
  if (wanted("kNN k=30")) {
    std::size_t pt = 0, st = 0;
    const double p = best_ms(reps, [&] {
      pt = 0;
      for (Index i = 0; i < n; ++i)
        pt += static_cast<std::size_t>(sorted_tree->nearestKSearch(i, kK, idx, d2));
    });
    const auto [s, c] = both([&](const NeighborIndex<float>& t) {
      st = 0;
      const Status ok = for_each_neighborhood(span, KnnSearch<float>{t, kK, &buf},
                                              [&](Index, Span<const Neighbor<float>> l) { st += l.size(); });
      g_sink = g_sink + static_cast<double>(ok == Status::ok);
    });
    g_sink = g_sink + static_cast<double>(pt + st);
    row("kNN k=30", p, s, c, pt == st ? "same neighbour count" : "NEIGHBOUR COUNTS DIFFER");
  }
  for (const bool sorted : {true, false}) {
    if (!wanted(sorted ? "radius r=0.02 sorted" : "radius r=0.02 unsorted")) continue;
    const PclTree& t = sorted ? *sorted_tree : *unsorted_tree;
    std::size_t pt = 0, st = 0;
    const double p = best_ms(reps, [&] {
      pt = 0;
      for (Index i = 0; i < n; ++i)
        pt += static_cast<std::size_t>(t.radiusSearch(i, static_cast<double>(kRadius), idx, d2));
    });
    const auto [s, c] = both([&](const NeighborIndex<float>& t) {
      st = 0;
      const Status ok = for_each_neighborhood(span, RadiusSearch<float>{t, kRadius, kCap, sorted, &buf},
                                              [&](Index, Span<const Neighbor<float>> l) { st += l.size(); });
      g_sink = g_sink + static_cast<double>(ok == Status::ok);
    });
    g_sink = g_sink + static_cast<double>(pt + st);
    const std::string note =
        fmt("%.0f neighbours/point", static_cast<double>(st) / std::max<Index>(n, 1)) +
        (pt == st ? ", same count" : ", COUNTS DIFFER");
    row(sorted ? "radius r=0.02 sorted" : "radius r=0.02 unsorted", p, s, c, note);
  }

  // --- normals (k = 30, search included) ---------------------------------------------------------
  PclNormals::Ptr pcl_normals(new PclNormals);
  Matrix3Xf normals(3, n);
  VectorX<float> curvature(n);
  std::vector<PointStatus> status(static_cast<std::size_t>(n));
  {
    const bool timed = wanted("normals k=30");
    const double p = best_ms(timed ? reps : 1, [&] {
      pcl::NormalEstimation<pcl::PointXYZ, pcl::Normal> ne;
      ne.setInputCloud(cloud);
      ne.setSearchMethod(sorted_tree);
      ne.setKSearch(kK);
      ne.setViewPoint(0.0f, 0.0f, 0.0f);
      ne.compute(*pcl_normals);
    });
    BatchResult res;
    if (timed) {
      const auto [s, c] = both([&](const NeighborIndex<float>& t) {
        res = estimate_normals(span, KnnSearch<float>{t, kK}, NormalParams{},
                               make_mutable_point_span(normals), curvature,
                               Span<PointStatus>(status));
      });
      g_sink = g_sink + res.valid;
      row("normals k=30", p, s, c, "search included, tree built beforehand");
    }
  }
  // The same normals for both from here on: PCL's, copied.
  for (Index i = 0; i < n; ++i) {
    const pcl::Normal& q = (*pcl_normals)[static_cast<std::size_t>(i)];
    normals.col(i) << q.normal_x, q.normal_y, q.normal_z;
  }
  const auto nspan = make_point_span(normals);

  // --- RSD (r = 0.02, search included) -----------------------------------------------------------
  if (wanted("RSD pcl r=0.02") || wanted("RSD exact r=0.02")) {
    pcl::PointCloud<pcl::PrincipalRadiiRSD> out;
    const double p = best_ms(reps, [&] {
      pcl::RSDEstimation<pcl::PointXYZ, pcl::Normal, pcl::PrincipalRadiiRSD> est;
      est.setInputCloud(cloud);
      est.setInputNormals(pcl_normals);
      est.setSearchMethod(sorted_tree);
      est.setRadiusSearch(static_cast<double>(kRadius));
      est.setNrSubdivisions(kSubdivisions);
      est.setPlaneRadius(static_cast<double>(kPlaneRadius));
      est.compute(out);
    });
    VectorX<float> rmin(n), rmax(n);
    RsdParams params;
    params.radius = kRadius;
    params.plane_radius = kPlaneRadius;
    params.subdivisions = kSubdivisions;
    for (const RsdMethod m : {RsdMethod::pcl, RsdMethod::exact}) {
      if (!wanted(m == RsdMethod::pcl ? "RSD pcl r=0.02" : "RSD exact r=0.02")) continue;
      params.method = m;
      BatchResult res;
      // The cell grid last: the PCL comparison below reads its radii.
      const auto [s, c] = both([&](const NeighborIndex<float>& t) {
        res = estimate_rsd(span, nspan, RadiusSearch<float>{t, kRadius, kCap, false}, params, rmin,
                           rmax, Span<PointStatus>(status));
      });
      g_sink = g_sink + res.valid;
      std::string note = "same normals";
      if (m == RsdMethod::pcl) {
        double worst = 0.0;
        for (Index i = 0; i < n; ++i) {
          const auto& q = out[static_cast<std::size_t>(i)];
          if (q.r_max == 0.0f || status[static_cast<std::size_t>(i)] != PointStatus::ok) continue;
          worst = std::max({worst, std::abs(static_cast<double>(rmin(i)) - q.r_min) / q.r_min,
                            std::abs(static_cast<double>(rmax(i)) - q.r_max) / q.r_max});
        }
        note += fmt(", max rel. difference to PCL %.1e", worst);
      } else {
        note += "; PCL column = RSDEstimation (PCL has no exact RSD)";
      }
      row(m == RsdMethod::pcl ? "RSD pcl r=0.02" : "RSD exact r=0.02", p, s, c, note);
    }
  }

  // --- principal curvatures (r = 0.02, search included) ------------------------------------------
  if (wanted("curvatures r=0.02")) {
    pcl::PointCloud<pcl::PrincipalCurvatures> out;
    const double p = best_ms(reps, [&] {
      pcl::PrincipalCurvaturesEstimation<pcl::PointXYZ, pcl::Normal, pcl::PrincipalCurvatures> est;
      est.setInputCloud(cloud);
      est.setInputNormals(pcl_normals);
      est.setSearchMethod(unsorted_tree);
      est.setRadiusSearch(static_cast<double>(kRadius));
      est.compute(out);
    });
    VectorX<float> pc1(n), pc2(n), k1(n), k2(n);
    Matrix3Xf dir(3, n);
    BatchResult res;
    const auto [s, c] = both([&](const NeighborIndex<float>& t) {
      res = estimate_principal_curvatures(
          span, nspan, RadiusSearch<float>{t, kRadius, kCap, false},
          PrincipalCurvatureOut<float>{pc1, pc2, make_mutable_point_span(dir), k1, k2,
                                       Span<PointStatus>(status)});
    });
    g_sink = g_sink + res.valid;
    row("curvatures r=0.02", p, s, c, "same normals; unsorted search in both");
  }

  // --- Euclidean clusters (tolerance 0.01, tree build included)
  // -----------------------------------
  if (wanted("clusters tol=0.01")) {
    std::vector<pcl::PointIndices> pcl_clusters;
    const double p = best_ms(reps, [&] {
      pcl::EuclideanClusterExtraction<pcl::PointXYZ> ec;
      ec.setClusterTolerance(static_cast<double>(kTolerance));
      ec.setMinClusterSize(1);
      ec.setMaxClusterSize(static_cast<pcl::uindex_t>(std::numeric_limits<Index>::max()));
      ec.setSearchMethod(PclTree::Ptr(new PclTree(false)));
      ec.setInputCloud(cloud);
      pcl_clusters.clear();
      ec.extract(pcl_clusters);
    });
    Clusters sg, sg_cells;
    const auto clusters_on = [&](const NeighborIndexParams& tp, Clusters& out) {
      NeighborIndex<float> t;
      if (t.build(span, tp) != Status::ok) return;
      ClusterParams cp;
      cp.tolerance = kTolerance;
      cp.min_size = 1;
      out = euclidean_clusters(span, t, cp);
    };
    const double s = best_ms(reps, [&] { clusters_on(tree_params(), sg); });
    const double c = best_ms(reps, [&] { clusters_on(cell_params(), sg_cells); });
    const std::string note =
        std::to_string(sg.clusters.size()) + " clusters" +
        (sg.clusters.size() == pcl_clusters.size() ? " in both" : ", PCL COUNT DIFFERS") +
        (sg_cells.clusters.size() == sg.clusters.size() ? "" : ", CELLS COUNT DIFFERS") +
        "; tree build included";
    row("clusters tol=0.01", p, s, c, note);
  }
}

std::string cpu_model() {
  std::ifstream f("/proc/cpuinfo");
  std::string line;
  while (std::getline(f, line))
    if (line.rfind("model name", 0) == 0) return line.substr(line.find(':') + 2);
  return "unknown";
}

std::string json_escape(const std::string& s) {
  std::string o;
  for (char c : s) {
    if (c == '"' || c == '\\') o += '\\';
    o += c;
  }
  return o;
}

std::vector<Index> parse_sizes(const std::string& s) {
  std::vector<Index> out;
  std::stringstream ss(s);
  std::string item;
  while (std::getline(ss, item, ','))
    if (!item.empty()) out.push_back(static_cast<Index>(std::atol(item.c_str())));
  return out;
}

}  // namespace

int main(int argc, char** argv) {
  std::vector<Index> sizes = {10000, 30000, 100000, 300000};
  int reps = 3;
  std::string data = SURFGRASP_SHARED_DATA_DIR;
  std::string json;
  bool real = true;
  for (int a = 1; a < argc; ++a) {
    const std::string arg = argv[a];
    const bool has_value = a + 1 < argc;
    if (arg == "--sizes" && has_value) {
      sizes = parse_sizes(argv[++a]);
    } else if (arg == "--reps" && has_value) {
      reps = std::max(1, std::atoi(argv[++a]));
    } else if (arg == "--data" && has_value) {
      data = argv[++a];
    } else if (arg == "--json" && has_value) {
      json = argv[++a];
    } else if (arg == "--stage" && has_value) {
      g_stage_filter = argv[++a];
    } else if (arg == "--no-real") {
      real = false;
    } else {
      std::fprintf(stderr,
                   "usage: vs_pcl [--sizes N,N,...] [--reps R] [--data DIR] [--no-real] "
                   "[--json FILE] [--stage TEXT]\n");
      return arg == "--help" || arg == "-h" ? 0 : 2;
    }
  }

  std::vector<Input> inputs;
  for (const Index n : sizes)
    inputs.push_back(Input{"bench_cloud(" + std::to_string(n) + ")", bench::bench_cloud(n)});
  if (real) {
    load_real(data, "milk.pcd", std::numeric_limits<float>::infinity(), inputs);
    load_real(data, "table_scene_mug_stereo_textured.pcd", kSceneMaxZ, inputs);
  }

  std::vector<Row> rows;
  for (const Input& in : inputs) run_cloud(in, reps, rows);

  const std::string cpu = cpu_model();
  std::printf("# vs_pcl: PCL %s vs surfgrasp %s\n\n", PCL_VERSION_PRETTY, SURFGRASP_VERSION_STRING);
  std::printf(
      "Single thread, float clouds, times in ms: the best of %d repetitions (wall clock) for "
      "each library and stage. CPU: %s; compiler: g++ %s; no -march (generic x86-64, as "
      "Debian's PCL). The mug scene is its finite points with z < 1.5 m.\n\n",
      reps, cpu.c_str(), __VERSION__);
  std::printf(
      "| stage | cloud | points | PCL ms | surfgrasp nanoflann ms | PCL / nanoflann | surfgrasp cells (default) ms "
      "| PCL / cells | notes |\n");
  std::printf("| --- | --- | ---: | ---: | ---: | ---: | ---: | ---: | --- |\n");
  for (const Row& r : rows)
    std::printf("| %s | %s | %d | %.2f | %.2f | %.2f | %.2f | %.2f | %s |\n", r.stage.c_str(),
                r.cloud.c_str(), static_cast<int>(r.points), r.pcl_ms, r.sg_ms, r.pcl_ms / r.sg_ms,
                r.cells_ms, r.pcl_ms / r.cells_ms, r.note.c_str());

  if (!json.empty()) {
    std::ofstream f(json);
    f << "{\n  \"pcl\": \"" << PCL_VERSION_PRETTY << "\",\n  \"surfgrasp\": \""
      << SURFGRASP_VERSION_STRING << "\",\n  \"cpu\": \"" << json_escape(cpu)
      << "\",\n  \"compiler\": \"" << json_escape(__VERSION__) << "\",\n  \"repetitions\": " << reps
      << ",\n  \"statistic\": \"best\",\n  \"rows\": [\n";
    for (std::size_t i = 0; i < rows.size(); ++i) {
      const Row& r = rows[i];
      f << "    {\"stage\": \"" << json_escape(r.stage) << "\", \"cloud\": \""
        << json_escape(r.cloud) << "\", \"points\": " << r.points << ", \"pcl_ms\": " << r.pcl_ms
        << ", \"surfgrasp_ms\": " << r.sg_ms << ", \"ratio\": " << r.pcl_ms / r.sg_ms
        << ", \"surfgrasp_cells_ms\": " << r.cells_ms << ", \"cells_ratio\": " << r.pcl_ms / r.cells_ms
        << ", \"notes\": \"" << json_escape(r.note) << "\"}" << (i + 1 < rows.size() ? "," : "")
        << "\n";
    }
    f << "  ]\n}\n";
    if (!f) {
      std::fprintf(stderr, "vs_pcl: cannot write %s\n", json.c_str());
      return 1;
    }
  }
  return 0;
}
