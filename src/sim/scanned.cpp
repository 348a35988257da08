// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: 2026 surfgrasp contributors
#include "surfgrasp/sim/scanned.hpp"

#include <algorithm>
#include <cmath>

#include <Eigen/Eigenvalues>
#include <nlohmann/json.hpp>

namespace surfgrasp::sim {
namespace {

constexpr double kPi = 3.141592653589793238462643383279502884;

bool parse_label(const std::string& s, MeshLabel& out) {
  for (const MeshLabel l : {MeshLabel::box, MeshLabel::cylinder, MeshLabel::sphere, MeshLabel::other})
    if (s == to_string(l)) {
      out = l;
      return true;
    }
  return false;
}

// A finite number at j[key] (j an object).
bool number(const nlohmann::json& j, const char* key, double& out) {
  const auto it = j.find(key);
  if (it == j.end() || !it->is_number()) return false;
  out = it->get<double>();
  return std::isfinite(out);
}

// A string at j[key], or "" where it is absent; false when it is there but not a string.
bool optional_string(const nlohmann::json& j, const char* key, std::string& out) {
  const auto it = j.find(key);
  if (it == j.end()) return true;
  if (!it->is_string()) return false;
  out = it->get<std::string>();
  return true;
}

// The reason an entry of labels.json cannot be used, or "" when it reads into `o`.
std::string parse_entry(const nlohmann::json& e, ScannedObject& o) {
  if (!e.is_object()) return "is not an object";
  const auto cls = e.find("class");
  if (cls == e.end() || !cls->is_string() || !parse_label(cls->get<std::string>(), o.label))
    return "has no class box, cylinder, sphere or other";
  const auto ext = e.find("extents_m");
  if (ext == e.end() || !ext->is_array() || ext->size() != 3) return "has no three extents_m";
  for (int k = 0; k < 3; ++k) {
    const auto& v = (*ext)[static_cast<std::size_t>(k)];
    if (!v.is_number() || !(v.get<double>() > 0.0) || !std::isfinite(v.get<double>()))
      return "has an extent that is not a positive number";
    o.extents(k) = v.get<double>();
  }
  const auto stats = e.find("stats");
  if (stats == e.end() || !stats->is_object() || !number(*stats, "fill", o.fill) ||
      !number(*stats, "circularity", o.circularity) || !number(*stats, "sphericity", o.sphericity))
    return "has no stats fill, circularity and sphericity";
  if (!optional_string(e, "note", o.note) || !optional_string(e, "family", o.family))
    return "has a note or family that is not a string";
  return "";
}

}  // namespace

const char* to_string(MeshLabel label) {
  switch (label) {
    case MeshLabel::box: return "box";
    case MeshLabel::cylinder: return "cylinder";
    case MeshLabel::sphere: return "sphere";
    case MeshLabel::other: return "other";
  }
  return "other";
}

const char* to_string(RestPose pose) {
  switch (pose) {
    case RestPose::upright: return "upright";
    case RestPose::lying: return "lying";
    case RestPose::tilted: return "tilted";
  }
  return "upright";
}

bool ScannedObject::primitive(PrimitiveClass& cls) const {
  switch (label) {
    case MeshLabel::box: cls = PrimitiveClass::box; return true;
    case MeshLabel::cylinder: cls = PrimitiveClass::cylinder; return true;
    case MeshLabel::sphere: cls = PrimitiveClass::sphere; return true;
    case MeshLabel::other: return false;
  }
  return false;
}

PrimitiveClass ScannedObject::nearest_primitive() const {
  PrimitiveClass cls;
  if (primitive(cls)) return cls;
  if (sphericity > 0.85) return PrimitiveClass::sphere;
  if (circularity > 0.95) return PrimitiveClass::cylinder;
  return PrimitiveClass::box;
}

io::IoResult read_scanned_catalogue(const std::string& dir, std::vector<ScannedObject>& out) {
  const std::string path = dir + "/labels.json";
  std::vector<std::uint8_t> bytes;
  if (io::IoResult r = io::detail::read_file(path, bytes); !r) return r;
  const nlohmann::json j = nlohmann::json::parse(bytes.begin(), bytes.end(), nullptr, /*allow_exceptions=*/false);
  if (j.is_discarded()) return {false, path + ": not JSON"};
  const auto objects = j.is_object() ? j.find("objects") : j.end();
  if (objects == j.end() || !objects->is_object() || objects->empty())
    return {false, path + ": no \"objects\" (an object of name: entry)"};
  std::vector<ScannedObject> list;
  for (auto it = objects->begin(); it != objects->end(); ++it) {
    ScannedObject o;
    o.name = it.key();
    if (o.name.empty() || o.name.find('/') != std::string::npos)
      return {false, path + ": object name " + io::detail::quoted(o.name) + " is not a file stem"};
    const std::string why = parse_entry(it.value(), o);
    if (!why.empty()) return {false, path + ": object " + io::detail::quoted(o.name) + " " + why};
    list.push_back(std::move(o));
  }
  // nlohmann's objects iterate in key order already; sorted again so the order is the contract.
  std::sort(list.begin(), list.end(), [](const ScannedObject& a, const ScannedObject& b) { return a.name < b.name; });
  out = std::move(list);
  return {};
}

io::IoResult load_scanned_mesh(const std::string& dir, const ScannedObject& object,
                               std::shared_ptr<const MeshSurface>& out) {
  const std::string path = dir + "/" + object.name + ".obj";
  TriangleMesh mesh;
  if (io::IoResult r = read_obj(path, mesh); !r) return r;
  auto surface = MeshSurface::build(std::move(mesh));
  if (!surface) return {false, path + ": no triangle of positive area"};
  out = std::move(surface);
  return {};
}

Eigen::Isometry3d rest_on_table(const MeshSurface& surface, RestPose pose, const Eigen::Vector2d& xy, Rng& rng) {
  const TriangleMesh& m = surface.mesh();
  const double yaw = rng.uniform(0.0, 2 * kPi);
  const double toss = rng.uniform();
  const double tilt = rng.uniform(10.0, 25.0) * kPi / 180.0;
  const double tilt_axis = rng.uniform(0.0, 2 * kPi);
  Eigen::Matrix3d R = Eigen::Matrix3d::Identity();
  if (pose == RestPose::lying) {
    // The horizontal principal axes of the surface: its exact second moments, triangle by
    // triangle (the integral of x x^T over a triangle is A/12 (sum v_i v_i^T + s s^T), s = sum v_i).
    Eigen::Vector2d mean = Eigen::Vector2d::Zero();
    Eigen::Matrix2d cov = Eigen::Matrix2d::Zero();
    double total = 0.0;
    for (const Eigen::Vector3i& f : m.triangles) {
      const Eigen::Vector3d a = m.vertices.col(f(0)), b = m.vertices.col(f(1)), c = m.vertices.col(f(2));
      const double w = 0.5 * (b - a).cross(c - a).norm();
      const Eigen::Vector2d s = (a + b + c).head<2>();
      total += w;
      mean += w * s / 3.0;
      cov += w / 12.0 *
             (a.head<2>() * a.head<2>().transpose() + b.head<2>() * b.head<2>().transpose() +
              c.head<2>() * c.head<2>().transpose() + s * s.transpose());
    }
    mean /= total;
    cov = cov / total - mean * mean.transpose();
    const Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> eig(cov);
    const Eigen::Vector2d axis = eig.eigenvectors().col(toss < 0.5 ? 1 : 0);  // the longer, or the other
    R = Eigen::AngleAxisd(kPi / 2, Eigen::Vector3d(axis.x(), axis.y(), 0.0)).toRotationMatrix();
  } else if (pose == RestPose::tilted) {
    R = Eigen::AngleAxisd(tilt, Eigen::Vector3d(std::cos(tilt_axis), std::sin(tilt_axis), 0.0)).toRotationMatrix();
  }
  R = Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix() * R;
  Eigen::AlignedBox3d box;
  for (Index i = 0; i < m.vertices.cols(); ++i) box.extend(R * m.vertices.col(i));
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = R;
  T.translation() = Eigen::Vector3d(xy.x() - box.center().x(), xy.y() - box.center().y(), -box.min().z());
  return T;
}

}  // namespace surfgrasp::sim
