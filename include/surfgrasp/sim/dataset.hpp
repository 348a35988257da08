// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: 2026 surfgrasp contributors
#pragma once

/// @file
/// Data sets of object descriptors from the simulator, for training and validating the
/// classifier (docs/classification.md).
///
/// Objects come from two sources: the procedural families of sim/objects.hpp (so many objects
/// per family, each drawn once and seen from several views) and, where a folder is given, the
/// scanned meshes of a catalogue (sim/scanned.hpp), each seen upright, lying and tilted. Every
/// capture is segmented and described (GRSD and GPCSD).
///
/// The split is by object: every view of an object, and every object of a near-duplicate mesh
/// family, is on one side. Within each class, every `validation_every`-th object (procedural:
/// by index in its family; meshes: by group, in name order) is for validation. Scanned objects
/// labelled "other" are never trained on; they are kept, marked, for the report.

#include <functional>
#include <string>
#include <vector>

#include "surfgrasp/descriptors/cluster_describer.hpp"
#include "surfgrasp/sim/objects.hpp"
#include "surfgrasp/sim/scanned.hpp"

namespace surfgrasp::sim {

struct DatasetParams {
  int objects_per_family = 24;  ///< procedural objects drawn per family
  int views_per_object = 4;     ///< captures of each procedural object
  std::string mesh_dir;         ///< a scanned catalogue (labels.json + OBJ files); empty: none
  int views_per_mesh = 9;       ///< captures of each scanned object, cycling upright, lying, tilted
  double min_distance = 0.6, max_distance = 1.6;     ///< camera to object (m)
  double min_elevation = 0.349, max_elevation = 1.222;  ///< above the table (rad): 20-70 deg
  int validation_every = 5;     ///< every n-th object of a class validates (n >= 2)
  int threads = 1;              ///< objects captured in parallel; 0: every core. The data do not depend on it.
  std::uint64_t seed = 1;
  CaptureParams capture{};
};

/// What makes an object hard: its sorted extents a >= b >= c.
struct ObjectKinds {
  bool flat = false;   ///< c <= 4 cm and c <= b / 2: discs, flat cans, thin boxes, game cases
  bool thin = false;   ///< b <= 3 cm: rods, markers
  bool small = false;  ///< a <= 6 cm: golf balls, stock cubes
};

/// The kinds of an object of extents `extents` (any order, m).
ObjectKinds object_kinds(const Eigen::Vector3d& extents);

struct DatasetSample {
  std::string object;     ///< "family#k" for a procedural object, the mesh's name for a scanned one
  std::string group;      ///< the unit of the split: the object, or its mesh family
  Index family = -1;      ///< procedural family, -1 for a scanned object
  PrimitiveClass cls = PrimitiveClass::box;  ///< the label; for "other", its nearest primitive
  bool other = false;     ///< a scanned object that is none of the three: never trained on
  bool validation = false;
  ObjectKinds kinds{};
  RestPose pose = RestPose::upright;  ///< scanned objects; procedural ones rest as their family does
  View view{};
  std::uint64_t seed = 0; ///< the capture's seed (capture_shape)
  Index points = 0;       ///< cluster size
  Descriptor grsd{}, gpcsd{};
};

struct Dataset {
  std::vector<DatasetSample> samples;  ///< procedural objects family by family, then the meshes by name
  Index failed = 0;                    ///< captures left out: too few points, or no descriptor
  Index objects = 0;                   ///< objects drawn or loaded
};

/// Capture and describe every object as `params` says.
/// `progress`, when given, is called with (captures done, total) from the calling thread.
/// @return ok, or the error of the catalogue or a mesh that does not read (nothing is produced).
io::IoResult make_dataset(const DatasetParams& params, const DescriptorSettings& settings, Dataset& out,
                          const std::function<void(Index, Index)>& progress = nullptr);

}  // namespace surfgrasp::sim
