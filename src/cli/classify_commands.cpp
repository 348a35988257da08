// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: 2026 surfgrasp contributors
// `describe`, `classify` and `render`: descriptors, the MLP and its simulated data.
#include <sys/stat.h>

#include <cstdio>
#include <fstream>
#include <iostream>
#include <map>
#include <sstream>

#include "classify_common.hpp"
#include "commands.hpp"
#include "image.hpp"
#include "surfgrasp/classify/model_io.hpp"
#include "surfgrasp/classify/train.hpp"
#include "surfgrasp/io/pcd.hpp"
#include "surfgrasp/sim/dataset.hpp"
#include "util.hpp"

namespace surfgrasp::cli {

DescriptorKind parse_kind(const std::string& s) {
  DescriptorKind k;
  if (!parse_descriptor_kind(s, k)) throw CommandError{"--descriptor: expected grsd or gpcsd, got '" + s + "'"};
  return k;
}

DescriptorSettings settings_from(const DescriptorOptions& o, DescriptorSettings s) {
  if (o.voxel) s.voxel = *o.voxel;
  if (o.radius) s.radius = *o.radius;
  if (o.normals_radius) s.normals_radius = *o.normals_radius;
  if (o.rsd_method) s.rsd_method = *o.rsd_method == "pcl" ? RsdMethod::pcl : RsdMethod::exact;
  return s;
}

nlohmann::json settings_json(const DescriptorSettings& s) {
  return {{"voxel", s.voxel},
          {"radius", s.radius},
          {"normals_radius", s.normals_radius},
          {"rsd_method", s.rsd_method == RsdMethod::pcl ? "pcl" : "exact"}};
}

std::string pct(double f) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.2f %%", 100.0 * f);
  return buf;
}

namespace {

nlohmann::json scores_json(const Classification& c) {
  nlohmann::json j;
  for (int k = 0; k < kPrimitiveClassCount; ++k)
    j[to_string(static_cast<PrimitiveClass>(k))] = c.scores[static_cast<std::size_t>(k)];
  return j;
}

// The descriptor of one cluster file, or a CommandError naming the file.
Descriptor describe_file(const std::string& path, DescriptorKind kind, const DescriptorSettings& s,
                         ClusterDescriber<float>& describer, Index& points) {
  const io::Cloud cloud = load_cloud(path);
  const Matrix3Xf pts = points_in_metres(cloud, path);
  points = 0;
  for (Index i = 0; i < pts.cols(); ++i) points += is_valid_point(pts.col(i));
  Descriptor d;
  const Status st = describer.describe(make_point_span(pts), s, kind, d);
  if (st == Status::empty_input) throw CommandError{path + ": no finite points"};
  check(st, path + ": descriptor");
  return d;
}

}  // namespace

std::string dirname_of(const std::string& path) {
  const auto slash = path.rfind('/');
  return slash == std::string::npos ? std::string() : path.substr(0, slash);
}

// A normalised confusion matrix as a picture (rows: true class, columns: predicted).
void confusion_png(const std::string& path, const std::string& title, const double conf[3][3]) {
  const int cell = 110, left = 110, top = 70;
  Image img(left + 3 * cell + 20, top + 3 * cell + 50);
  img.text(10, 10, title, {0, 0, 0}, 2);
  img.text(left, top - 22, "predicted ->", {80, 80, 80}, 2);
  for (int r = 0; r < 3; ++r) {
    double row = conf[r][0] + conf[r][1] + conf[r][2];
    img.text(8, top + r * cell + cell / 2 - 6, to_string(static_cast<PrimitiveClass>(r)), {0, 0, 0}, 2);
    for (int c = 0; c < 3; ++c) {
      const double f = row > 0 ? conf[r][c] / row : 0.0;
      const auto shade = static_cast<std::uint8_t>(255 - 200 * f);
      img.fill_rect(left + c * cell, top + r * cell, left + (c + 1) * cell - 2, top + (r + 1) * cell - 2,
                    {shade, shade, 255});
      char buf[32];
      std::snprintf(buf, sizeof buf, "%.3f", f);
      const Rgb ink = f > 0.5 ? Rgb{255, 255, 255} : Rgb{0, 0, 0};
      img.text(left + c * cell + (cell - Image::text_width(buf, 3)) / 2, top + r * cell + cell / 2 - 10, buf, ink, 3);
    }
  }
  for (int c = 0; c < 3; ++c) {
    const std::string name = to_string(static_cast<PrimitiveClass>(c));
    img.text(left + c * cell + (cell - Image::text_width(name, 2)) / 2, top + 3 * cell + 8, name, {0, 0, 0}, 2);
  }
  img.write_png(path);
}

int run_describe(const DescribeOptions& o) {
  const DescriptorKind kind = parse_kind(o.descriptor);
  const DescriptorSettings s = settings_from(o.d, DescriptorSettings{});
  ClusterDescriber<float> describer;
  Index points = 0;
  const Descriptor d = describe_file(o.cluster, kind, s, describer, points);
  nlohmann::json j;
  j["file"] = o.cluster;
  j["descriptor"] = to_string(kind);
  j["bins"] = std::vector<float>(d.bins.begin(), d.bins.begin() + d.size());
  j["voxels"] = d.voxels;
  j["points"] = points;
  j["settings"] = settings_json(s);
  print_json(j);
  return 0;
}

int run_classify(const ClassifyOptions& o) {
  MlpModel model;
  if (!o.model.empty()) {
    if (const ModelResult r = load_model(o.model, model); !r) throw CommandError{r.message};
    if (o.descriptor && parse_kind(*o.descriptor) != model.descriptor)
      throw CommandError{o.model + ": the model is for " + to_string(model.descriptor) + ", not --descriptor " +
                         *o.descriptor};
  } else {
    model = builtin_model(o.descriptor ? parse_kind(*o.descriptor) : DescriptorKind::grsd);
  }
  ClusterDescriber<float> describer;
  int failed = 0;
  for (const auto& file : o.clusters) {
    try {
      Index points = 0;
      const Descriptor d = describe_file(file, model.descriptor, model.settings, describer, points);
      const Classification c = classify(model, d);
      check(c.status, file + ": classification");
      nlohmann::json j;
      j["file"] = file;
      j["class"] = to_string(c.cls);
      j["scores"] = scores_json(c);
      j["descriptor"] = to_string(model.descriptor);
      j["points"] = points;
      j["voxels"] = d.voxels;
      print_json(j);
    } catch (const std::exception& e) {
      // The batch goes on; the file's own line says why it has no class.
      const std::string why = dynamic_cast<const std::bad_alloc*>(&e) ? file + ": out of memory" : e.what();
      std::fprintf(stderr, "surfgrasp: %s\n", why.c_str());
      print_json({{"file", file}, {"class", nullptr}, {"scores", nullptr}, {"error", why}});
      ++failed;
    } catch (const CommandError& e) {
      std::fprintf(stderr, "surfgrasp: %s\n", e.message.c_str());
      print_json({{"file", file}, {"class", nullptr}, {"scores", nullptr}, {"error", e.message}});
      ++failed;
    }
  }
  return failed ? 1 : 0;
}

int run_render(const RenderOptions& o) {
  std::vector<Index> families;
  if (o.families.empty()) {
    for (std::size_t f = 0; f < sim::object_families().size(); ++f) families.push_back(static_cast<Index>(f));
  } else {
    for (const auto& name : o.families) {
      const Index f = sim::find_object_family(name);
      if (f < 0) {
        std::string all;
        for (const auto& fam : sim::object_families()) all += std::string(all.empty() ? "" : ", ") + fam.name;
        throw CommandError{"--family: unknown family '" + name + "' (one of: " + all + ")"};
      }
      families.push_back(f);
    }
  }
  make_dir(o.out_dir);
  sim::Rng rng(o.seed);
  sim::CaptureParams cp;
  if (o.artefacts) cp.noise = sim::KinectNoise::with_artefacts();
  nlohmann::json truth = nlohmann::json::array();
  Progress progress("rendering");
  long done = 0;
  const long total = static_cast<long>(families.size()) * o.count;
  for (const Index f : families) {
    for (int k = 0; k < o.count; ++k) {
      sim::View v;
      v.distance = o.distance;
      v.elevation = o.elevation ? *o.elevation : rng.uniform(0.35, 1.05);
      v.azimuth = o.azimuth ? *o.azimuth : rng.uniform(0.0, 2 * constants::pi<double>);
      const std::uint64_t seed = rng.next();
      sim::ObjectCapture cap;
      const Status st = sim::capture_object(f, v, seed, cp, cap);
      progress.update(++done, total);
      const std::string name = std::string(sim::object_families()[static_cast<std::size_t>(f)].name) + "_" +
                               std::to_string(k) + ".pcd";
      nlohmann::json t;
      t["family"] = sim::object_families()[static_cast<std::size_t>(f)].name;
      t["class"] = to_string(cap.cls);
      t["distance"] = v.distance;
      t["elevation"] = v.elevation;
      t["azimuth"] = v.azimuth;
      t["seed"] = seed;
      t["status"] = to_string(st);
      const Eigen::Isometry3d T_camera_object = cap.T_world_camera.inverse() * cap.object.T_world_shape;
      const Eigen::Quaterniond q(T_camera_object.linear());
      const Eigen::Vector3d p = T_camera_object.translation();
      t["object_position"] = {p.x(), p.y(), p.z()};
      t["object_orientation"] = {q.w(), q.x(), q.y(), q.z()};
      t["points"] = cap.cluster.cols();
      if (st == Status::ok) {
        const std::string path = join(o.out_dir, name);
        const io::Cloud cloud = io::make_cloud(make_point_span(cap.cluster));
        if (const io::IoResult r = io::write_pcd(path, cloud, io::Encoding::binary); !r) throw CommandError{r.message};
        t["file"] = path;
      }
      truth.push_back(t);
    }
  }
  write_truth(o.out_dir, truth, "captures");
  return 0;
}

}  // namespace surfgrasp::cli
