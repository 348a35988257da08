// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: 2026 surfgrasp contributors
#pragma once
// The real clouds of ../shared/data for the tests that use them. A file that is absent is reported
// (support/skip.hpp: Skipped, or a failure with SURFGRASP_REQUIRE_DATA); a file that is there but
// does not read is a failure.

#include <fstream>
#include <string>
#include <vector>

#include "catch.hpp"
#include "skip.hpp"
#include "surfgrasp/io/cloud.hpp"

namespace surfgrasp::test {

inline std::string shared_path(const std::string& name) { return std::string(SURFGRASP_SHARED_DATA_DIR) + "/" + name; }

/// ../shared/meshes/gso/`name`: the scanned household meshes (Google Scanned Objects, CC BY 4.0).
inline std::string shared_mesh_path(const std::string& name) {
  return std::string(SURFGRASP_SHARED_MESH_DIR) + "/" + name;
}

/// Whether the file `path` is there; when it is not, the absence is reported (skip_part).
inline bool present(const std::string& path) {
  if (std::ifstream(path)) return true;
  skip_part(path + " is absent");
  return false;
}

/// Whether ../shared/data/`name` is there; when it is not, the absence is reported (skip_part).
inline bool shared_present(const std::string& name) { return present(shared_path(name)); }

/// Read ../shared/data/`name` into `cloud`; false when the file is absent (reported: skip_part).
inline bool load_shared(const std::string& name, io::Cloud& cloud) {
  if (!shared_present(name)) return false;
  const std::string path = shared_path(name);
  const io::IoResult r = io::read_cloud(path, cloud);
  INFO(r.message);
  REQUIRE(r.ok);
  return true;
}

/// One of PCL's organized real frames, in float.
struct SharedFrame {
  std::string name;  ///< the file's name
  Eigen::Matrix3Xf points;
  Index width = 0, height = 0;
};

/// PCL's two organized real frames that are present, the mug scene first, then the milk scene;
/// each absent one is reported (skip_part).
inline std::vector<SharedFrame> load_real_frames() {
  std::vector<SharedFrame> out;
  for (const char* name : {"table_scene_mug_stereo_textured.pcd", "milk_cartoon_all_small_clorox.pcd"}) {
    io::Cloud c;
    if (!load_shared(name, c)) continue;
    out.push_back({name, c.xyz<float>(), static_cast<Index>(c.width), static_cast<Index>(c.height)});
  }
  return out;
}

}  // namespace surfgrasp::test
