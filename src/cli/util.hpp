// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: 2026 surfgrasp contributors
#pragma once
// Helpers shared by the subcommands.

#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <string>

#include <nlohmann/json.hpp>

#include "commands.hpp"

namespace surfgrasp::cli {

using Clock = std::chrono::steady_clock;
inline double ms_since(Clock::time_point t0) {
  return std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
}

/// Read a cloud with x, y, z or throw a CommandError naming the file.
inline io::Cloud load_cloud(const std::string& path) {
  io::Cloud c;
  if (const io::IoResult r = io::read_cloud(path, c); !r) throw CommandError{r.message};
  if (!c.has_xyz()) throw CommandError{path + ": the cloud has no x, y, z fields"};
  return c;
}

/// Create `dir` (one level) unless it exists.
inline void make_dir(const std::string& dir) {
  if (dir.empty()) return;
  if (mkdir(dir.c_str(), 0755) != 0 && errno != EEXIST) throw CommandError{dir + ": cannot create the folder"};
}

inline std::string join(const std::string& dir, const std::string& file) {
  return dir.empty() ? file : dir + "/" + file;
}

/// JSON has no NaN: undefined figures are null.
inline nlohmann::json number_or_null(double v) {
  return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(nullptr);
}

inline void check(Status s, const std::string& what) {
  if (s != Status::ok) throw CommandError{what + ": " + to_string(s)};
}

/// A one-line progress display on stderr, shown only when stderr is a terminal.
class Progress {
 public:
  explicit Progress(std::string what) : what_(std::move(what)), tty_(isatty(fileno(stderr)) != 0) {}
  ~Progress() {
    if (tty_ && shown_) std::fputs("\n", stderr);
  }
  void update(long done, long total) {
    if (!tty_) return;
    const int pct = total > 0 ? static_cast<int>(100 * done / total) : 0;
    if (pct == last_ && done != total) return;
    last_ = pct;
    shown_ = true;
    std::fprintf(stderr, "\r%s: %ld/%ld (%d%%)", what_.c_str(), done, total, pct);
    std::fflush(stderr);
  }

 private:
  std::string what_;
  bool tty_;
  bool shown_ = false;
  int last_ = -1;
};

}  // namespace surfgrasp::cli
