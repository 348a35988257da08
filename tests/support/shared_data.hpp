// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: 2026 surfgrasp contributors
#pragma once
// The real clouds of ../shared/data for the tests that use them: a test skips (with a warning)
// when the file is absent, and fails when it is there but does not read.

#include <fstream>
#include <string>

#include "catch.hpp"
#include "surfgrasp/io/cloud.hpp"

namespace surfgrasp::test {

inline std::string shared_path(const std::string& name) { return std::string(SURFGRASP_SHARED_DATA_DIR) + "/" + name; }

/// Read ../shared/data/`name` into `cloud`; false (after a WARN) when the file is absent.
inline bool load_shared(const std::string& name, io::Cloud& cloud) {
  const std::string path = shared_path(name);
  if (!std::ifstream(path)) {
    WARN("skipped: " << path << " is absent");
    return false;
  }
  const io::IoResult r = io::read_cloud(path, cloud);
  INFO(r.message);
  REQUIRE(r.ok);
  return true;
}

}  // namespace surfgrasp::test
