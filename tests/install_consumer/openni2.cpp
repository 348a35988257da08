// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: 2026 surfgrasp contributors
// Builds against an installed surfgrasp's openni2 component: opens the device at argv[1] and
// reads a few frames. scripts/test.sh runs it on the tests' synthetic OpenNI2 driver.
#include <cstdio>

#include <surfgrasp/capture/openni2.hpp>

int main(int argc, char** argv) {
  surfgrasp::OpenNI2Options options;
  if (argc > 1) options.uri = argv[1];
  surfgrasp::OpenNI2Camera camera;
  if (camera.open(options) != surfgrasp::CaptureStatus::ok) {
    std::fprintf(stderr, "%s\n", camera.last_error().c_str());
    return 1;
  }
  surfgrasp::CaptureFrame frame;
  for (int n = 0; n < 3; ++n) {
    if (camera.read(frame) != surfgrasp::CaptureStatus::ok) {
      std::fprintf(stderr, "%s\n", camera.last_error().c_str());
      return 1;
    }
  }
  std::printf("surfgrasp::openni2: %s, frame %lld, %ldx%ld, %ld points (intrinsics: %s)\n", camera.device_name().c_str(),
              static_cast<long long>(frame.device_index), static_cast<long>(frame.width), static_cast<long>(frame.height),
              static_cast<long>(frame.finite_points), surfgrasp::to_string(camera.intrinsics_source()));
  return 0;
}
