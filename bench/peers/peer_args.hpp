// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: 2026 surfgrasp contributors
#pragma once
// The command line the side-by-side peers share: [--reps N] [--data DIR].

#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>

namespace surfgrasp::peer {

/// Reads --reps and --data into `reps` and `data` (left as given when absent). False, with the
/// usage on stderr, for anything else.
inline bool parse_reps_data(int argc, char** argv, const char* program, int& reps, std::string& data) {
  for (int a = 1; a < argc; ++a) {
    if (!std::strcmp(argv[a], "--reps") && a + 1 < argc) {
      reps = std::atoi(argv[++a]);
    } else if (!std::strcmp(argv[a], "--data") && a + 1 < argc) {
      data = argv[++a];
    } else {
      std::fprintf(stderr, "usage: %s [--reps N] [--data DIR]\n", program);
      return false;
    }
  }
  return true;
}

}  // namespace surfgrasp::peer
