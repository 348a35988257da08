// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: 2026 surfgrasp contributors
#include "surfgrasp/sim/dataset.hpp"

#include <algorithm>
#include <atomic>
#include <map>

#include "surfgrasp/core/parallel.hpp"
#include "surfgrasp/sim/scenes.hpp"

namespace surfgrasp::sim {
namespace {


// SplitMix64 finaliser: one well-mixed seed per (data-set seed, object, view).
std::uint64_t mix(std::uint64_t x) {
  x += 0x9e3779b97f4a7c15ULL;
  x = (x ^ (x >> 30)) * 0xbf58476d1ce4e5b9ULL;
  x = (x ^ (x >> 27)) * 0x94d049bb133111ebULL;
  return x ^ (x >> 31);
}

// One object to capture: a procedural family's k-th object, or a scanned mesh.
struct Job {
  Index family = -1;
  int k = 0;                                     // procedural: index in the family
  const ScannedObject* scanned = nullptr;        // scanned: the entry
  std::shared_ptr<const MeshSurface> surface{};  // scanned: the mesh
  bool validation = false;
  std::uint64_t seed = 0;
  std::vector<DatasetSample> samples{};
  Index failed = 0;
};

// Mesh groups (family or name) of each label in name order; every n-th validates.
void split_scanned(std::vector<Job>& jobs, int every) {
  std::map<MeshLabel, std::vector<std::string>> groups;
  for (const Job& j : jobs)
    if (j.scanned) groups[j.scanned->label].push_back(j.scanned->group());
  for (auto& [label, g] : groups) {
    std::sort(g.begin(), g.end());
    g.erase(std::unique(g.begin(), g.end()), g.end());
  }
  for (Job& j : jobs) {
    if (!j.scanned) continue;
    const auto& g = groups[j.scanned->label];
    const auto at = std::lower_bound(g.begin(), g.end(), j.scanned->group()) - g.begin();
    j.validation = at % every == every / 2;
  }
}

// Capture and describe every view of one object into job.samples.
void run_job(const DatasetParams& p, const DescriptorSettings& settings, ClusterDescriber<float>& describer, Job& job) {
  const auto families = object_families();
  Shape object;
  DatasetSample base;
  base.validation = job.validation;
  int views = p.views_per_object;
  if (job.scanned) {
    base.object = base.group = job.scanned->name;
    base.group = job.scanned->group();
    base.cls = job.scanned->nearest_primitive();
    base.other = job.scanned->label == MeshLabel::other;
    base.kinds = object_kinds(job.scanned->extents);
    views = p.views_per_mesh;
  } else {
    const ObjectFamily& f = families[static_cast<std::size_t>(job.family)];
    Rng rng(job.seed);
    make_object(job.family, rng, object);
    base.object = base.group = std::string(f.name) + "#" + std::to_string(job.k);
    base.family = job.family;
    base.cls = f.cls;
    base.kinds = object_kinds(primitive_truth(object).dimensions);
  }
  ObjectCapture cap;
  for (int v = 0; v < views; ++v) {
    Rng rng(mix(job.seed ^ (static_cast<std::uint64_t>(v) << 32)));
    DatasetSample s = base;
    s.view.distance = rng.uniform(p.min_distance, p.max_distance);
    s.view.elevation = rng.uniform(p.min_elevation, p.max_elevation);
    s.view.azimuth = rng.uniform(0.0, 2.0 * constants::pi<double>);
    if (job.scanned) {
      s.pose = static_cast<RestPose>(v % 3);
      object = Shape::mesh(job.surface, rest_on_table(*job.surface, s.pose, Eigen::Vector2d::Zero(), rng));
    }
    s.seed = rng.next();
    if (capture_shape(object, s.cls, s.view, s.seed, p.capture, cap) == Status::ok &&
        describer.describe(make_point_span(cap.cluster), settings, s.grsd, s.gpcsd) == Status::ok) {
      s.points = static_cast<Index>(cap.cluster.cols());
      job.samples.push_back(std::move(s));
    } else {
      ++job.failed;
    }
  }
}

// The jobs: every procedural object, then every scanned one (loaded here).
io::IoResult make_jobs(const DatasetParams& p, std::vector<ScannedObject>& catalogue, std::vector<Job>& jobs) {
  const auto families = object_families();
  const std::uint64_t base = mix(p.seed);
  for (std::size_t f = 0; f < families.size(); ++f)
    for (int k = 0; k < p.objects_per_family; ++k) {
      Job j;
      j.family = static_cast<Index>(f);
      j.k = k;
      j.validation = k % p.validation_every == p.validation_every - 1;
      j.seed = mix(mix(base ^ f) ^ (static_cast<std::uint64_t>(k) << 20));
      jobs.push_back(std::move(j));
    }
  if (p.mesh_dir.empty()) return {};
  if (io::IoResult r = read_scanned_catalogue(p.mesh_dir, catalogue); !r) return r;
  for (std::size_t i = 0; i < catalogue.size(); ++i) {
    Job j;
    j.scanned = &catalogue[i];
    if (io::IoResult r = load_scanned_mesh(p.mesh_dir, catalogue[i], j.surface); !r) return r;
    j.seed = mix(mix(base ^ 0x5CA77EDull) ^ (static_cast<std::uint64_t>(i) << 20));
    jobs.push_back(std::move(j));
  }
  split_scanned(jobs, p.validation_every);
  return {};
}

}  // namespace

ObjectKinds object_kinds(const Eigen::Vector3d& extents) {
  Eigen::Vector3d e = extents.cwiseAbs();
  std::sort(e.data(), e.data() + 3, [](double a, double b) { return a > b; });
  ObjectKinds k;
  k.flat = e(2) <= 0.04 && e(2) <= 0.5 * e(1);
  k.thin = e(1) <= 0.03;
  k.small = e(0) <= 0.06;
  return k;
}

io::IoResult make_dataset(const DatasetParams& p, const DescriptorSettings& settings, Dataset& out,
                          const std::function<void(Index, Index)>& progress) {
  if (p.objects_per_family < 0 || p.views_per_object < 0 || p.views_per_mesh < 0 || p.validation_every < 2 ||
      p.threads < 0 || !(p.min_distance > 0.0) || p.max_distance < p.min_distance || p.max_elevation < p.min_elevation)
    return {false, "make_dataset: invalid parameters"};
  std::vector<ScannedObject> catalogue;
  std::vector<Job> jobs;
  if (io::IoResult r = make_jobs(p, catalogue, jobs); !r) return r;
  Index total = 0;
  for (const Job& j : jobs) total += j.scanned ? p.views_per_mesh : p.views_per_object;

  // The objects are pulled one by one by every thread; each object's data depend on its seed only.
  std::atomic<std::size_t> next{0};
  std::atomic<Index> done{0};
  Execution e;
  e.threads = p.threads;
  e.min_points_per_thread = 1;
  const int threads = surfgrasp::detail::thread_count(e, static_cast<Index>(jobs.size()));
  surfgrasp::detail::parallel_runs(threads, threads, [&](int t, Index, Index) {
    ClusterDescriber<float> describer;
    for (std::size_t i = next++; i < jobs.size(); i = next++) {
      run_job(p, settings, describer, jobs[i]);
      done += jobs[i].scanned ? p.views_per_mesh : p.views_per_object;
      if (t == 0 && progress) progress(done.load(), total);
    }
  });
  if (progress) progress(total, total);
  out = Dataset{};
  out.objects = static_cast<Index>(jobs.size());
  for (Job& j : jobs) {
    out.failed += j.failed;
    for (DatasetSample& s : j.samples) out.samples.push_back(std::move(s));
  }
  return {};
}

}  // namespace surfgrasp::sim
