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
#include <fstream>
#include <iostream>
#include <sstream>
#include <string>
#include <vector>

#include <Eigen/Geometry>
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

/// JSON arrays of a vector and of a quaternion (w, x, y, z).
inline nlohmann::json vec(const Eigen::Vector3d& v) { return {v.x(), v.y(), v.z()}; }
inline nlohmann::json quat(const Eigen::Quaterniond& q) { return {q.w(), q.x(), q.y(), q.z()}; }

/// `count` comma-separated finite numbers, or a CommandError naming the option `what`.
inline std::vector<double> parse_numbers(const std::string& s, std::size_t count, const std::string& what) {
  std::vector<double> v;
  std::istringstream in(s);
  std::string item;
  while (std::getline(in, item, ',')) {
    char* end = nullptr;
    const double x = std::strtod(item.c_str(), &end);
    if (item.empty() || end != item.c_str() + item.size() || !std::isfinite(x))
      throw CommandError{what + ": '" + item + "' is not a number"};
    v.push_back(x);
  }
  if (v.size() != count) throw CommandError{what + ": expected " + std::to_string(count) + " comma-separated numbers, got '" + s + "'"};
  return v;
}

/// JSON has no NaN: undefined figures are null.
inline nlohmann::json number_or_null(double v) {
  return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(nullptr);
}

/// Write a render's ground truth to `dir`/truth.json and print the command's one-line summary
/// {"<count_key>": n, "truth": path}.
inline void write_truth(const std::string& dir, const nlohmann::json& truth, const char* count_key) {
  const std::string path = join(dir, "truth.json");
  std::ofstream out(path, std::ios::trunc);
  out << truth.dump(1) << "\n";
  if (!out) throw CommandError{path + ": cannot write"};
  nlohmann::json j;
  j[count_key] = truth.size();
  j["truth"] = path;
  std::cout << j.dump() << "\n";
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
