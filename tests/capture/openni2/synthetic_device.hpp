// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: 2026 surfgrasp contributors
#pragma once
// What the synthetic OpenNI2 device serves, shared by the driver (synthetic_driver.cpp) and the
// tests that check the frames arriving through OpenNI2 against it.
//
// Device URIs: "surfgrasp-synthetic://<source>[?key=value&...]", sources
//   pattern  a closed-form depth image that changes every frame (pattern_depth_mm)
//   scene    a simulated table top (sim::make_table_scene with `seed`), in millimetres
// keys
//   w, h     resolution (640 x 480)          fps     frame rate (30)
//   fov      1: report the Kinect v1 field of view; 0: report 0, as OpenNI's Dummy device does
//   frames   stop after this many frames (0: never), for timeout tests
//   depth    0: the device has no depth sensor    color   1: it also has an RGB888 colour sensor
//   seed     the scene's seed (5)
//   pad      bytes of padding at the end of every row (a stride wider than the image)
//   lie      1: frames claim one column less than the mode (a misbehaving driver)

#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <string>

namespace surfgrasp::test::synthetic {

constexpr const char* kScheme = "surfgrasp-synthetic://";

/// The options of one device URI.
struct DeviceSpec {
  std::string source = "pattern";
  int width = 640, height = 480, fps = 30;
  bool report_fov = true;
  long frames = 0;
  bool depth = true, color = false;
  unsigned long long seed = 5;
  int pad = 0;
  bool lie = false;
};

/// Parse a URI; false when it is not one of ours or a value is malformed.
inline bool parse_uri(const char* uri, DeviceSpec& spec) {
  const std::size_t n = std::strlen(kScheme);
  if (uri == nullptr || std::strncmp(uri, kScheme, n) != 0) return false;
  const std::string rest(uri + n);
  const std::size_t q = rest.find('?');
  spec.source = rest.substr(0, q);
  if (spec.source != "pattern" && spec.source != "scene") return false;
  if (q == std::string::npos) return true;
  std::size_t at = q + 1;
  while (at < rest.size()) {
    std::size_t amp = rest.find('&', at);
    if (amp == std::string::npos) amp = rest.size();
    const std::string kv = rest.substr(at, amp - at);
    const std::size_t eq = kv.find('=');
    if (eq == std::string::npos) return false;
    const std::string key = kv.substr(0, eq), value = kv.substr(eq + 1);
    char* end = nullptr;
    const long long x = std::strtoll(value.c_str(), &end, 10);
    if (value.empty() || *end != '\0' || x < 0) return false;
    if (key == "w") spec.width = static_cast<int>(x);
    else if (key == "h") spec.height = static_cast<int>(x);
    else if (key == "fps") spec.fps = static_cast<int>(x);
    else if (key == "fov") spec.report_fov = x != 0;
    else if (key == "frames") spec.frames = static_cast<long>(x);
    else if (key == "depth") spec.depth = x != 0;
    else if (key == "color") spec.color = x != 0;
    else if (key == "seed") spec.seed = static_cast<unsigned long long>(x);
    else if (key == "pad") spec.pad = static_cast<int>(x);
    else if (key == "lie") spec.lie = x != 0;
    else return false;
    at = amp + 1;
  }
  return spec.width > 0 && spec.height > 0 && spec.width <= 4096 && spec.height <= 4096 && spec.fps > 0 &&
         spec.fps <= 10000 && spec.pad <= 4096;
}

/// The pattern source's depth (mm) at column u, row v of frame k: 0.6-2.1 m, a gap of no returns
/// (0) every 17th column, and a value past the 16-bit range never occurs.
inline std::uint16_t pattern_depth_mm(int u, int v, long k) {
  if (u % 17 == 5) return 0;
  return static_cast<std::uint16_t>(600 + (u * 7 + v * 3 + k * 11) % 1500);
}

/// The pattern's colour (RGB) at (u, v) of frame k.
inline void pattern_rgb(int u, int v, long k, std::uint8_t* rgb) {
  rgb[0] = static_cast<std::uint8_t>(u & 255);
  rgb[1] = static_cast<std::uint8_t>(v & 255);
  rgb[2] = static_cast<std::uint8_t>(k & 255);
}

/// The field of view the device reports at full Kinect v1 lens (fx = fy = 525 px at 640 wide).
inline double kinect_hfov(int width) { return 2.0 * std::atan(0.5 * width / (525.0 * width / 640.0)); }
inline double kinect_vfov(int width, int height) { return 2.0 * std::atan(0.5 * height / (525.0 * width / 640.0)); }

/// Frame timestamps (us) of the device clock: frame k at k / fps s after start.
inline std::uint64_t timestamp_us(long k, int fps) { return static_cast<std::uint64_t>(k) * 1000000ull / static_cast<std::uint64_t>(fps); }

}  // namespace surfgrasp::test::synthetic
