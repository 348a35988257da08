// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: 2026 surfgrasp contributors
#pragma once

/// @file
/// Real scanned household objects for the simulator: the catalogue of a folder of OBJ meshes
/// with a `labels.json` (the layout of ../shared/meshes/gso: Google Scanned Objects, "Scanned
/// Objects by Google Research", CC BY 4.0), the meshes themselves, and their resting poses on
/// the table.
///
/// labels.json: {"objects": {"<Name>": {"class": "box" | "cylinder" | "sphere" | "other",
/// "extents_m": [a, b, c], "stats": {"fill", "circularity", "sphericity"}, "note"?, "family"?}}};
/// `<Name>.obj` beside it.

#include <memory>
#include <string>
#include <vector>

#include "surfgrasp/core/primitive.hpp"
#include "surfgrasp/sim/mesh.hpp"
#include "surfgrasp/sim/random.hpp"

namespace surfgrasp::sim {

/// A scanned object's label: a primitive, or none of them.
enum class MeshLabel : std::uint8_t { box, cylinder, sphere, other };

/// "box", "cylinder", "sphere", "other".
const char* to_string(MeshLabel label);

/// One entry of labels.json.
struct ScannedObject {
  std::string name;   ///< the mesh file's stem: `<name>.obj`
  MeshLabel label = MeshLabel::other;
  Eigen::Vector3d extents = Eigen::Vector3d::Zero();  ///< oriented-box sides, descending (m)
  std::string family; ///< near-duplicate group (keep it on one side of a split); empty when none
  std::string note;   ///< where the object departs from a clean primitive; empty when none
  double fill = 0.0;         ///< volume / oriented-box volume (box ~1, cylinder ~0.785, sphere ~0.524)
  double circularity = 0.0;  ///< 1 - cv of the cross-section's radius on its most circular axis
  double sphericity = 0.0;   ///< 1 - cv of the surface's distance from its centroid

  /// The label as a primitive class; false for "other".
  bool primitive(PrimitiveClass& cls) const;
  /// The primitive an "other" object is nearest to, from its statistics: sphere when sphericity
  /// > 0.85, else cylinder when circularity > 0.95, else box. A primitive's own class otherwise.
  PrimitiveClass nearest_primitive() const;
  /// The group a split keeps together: the family, or the object itself.
  const std::string& group() const { return family.empty() ? name : family; }
};

/// Read `dir`/labels.json, objects in name order. Rejected whole, naming the file and the
/// entry: not JSON, no "objects", an entry without a known class, three positive extents or
/// the three statistics.
io::IoResult read_scanned_catalogue(const std::string& dir, std::vector<ScannedObject>& out);

/// Read `dir`/`object.name`.obj and build its surface.
io::IoResult load_scanned_mesh(const std::string& dir, const ScannedObject& object,
                               std::shared_ptr<const MeshSurface>& out);

}  // namespace surfgrasp::sim
