// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: 2026 surfgrasp contributors
#include "surfgrasp/sim/scanned.hpp"

#include "surfgrasp/sim/scenes.hpp"

#include <algorithm>
#include <cmath>

#include <nlohmann/json.hpp>
#include "../io/text.hpp"

namespace surfgrasp::sim {
namespace {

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

io::IoResult load_scene_meshes(const std::string& dir, bool with_other, std::vector<SceneMesh>& out) {
  std::vector<ScannedObject> catalogue;
  if (io::IoResult r = read_scanned_catalogue(dir, catalogue); !r) return r;
  std::vector<SceneMesh> meshes;
  for (const ScannedObject& o : catalogue) {
    SceneMesh m;
    m.name = o.name;
    m.other = o.label == MeshLabel::other;
    m.cls = o.nearest_primitive();
    if (m.other && !with_other) continue;
    if (io::IoResult r = load_scanned_mesh(dir, o, m.surface); !r) return r;
    meshes.push_back(std::move(m));
  }
  out = std::move(meshes);
  return {};
}

}  // namespace surfgrasp::sim
