// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: 2026 surfgrasp contributors
//
// libFuzzer entry point for the PLY reader. Any input must be either rejected with a message
// naming the input, or accepted as a valid cloud with x, y, z that saves as PCD (binary and
// binary_compressed) and reads back equal.
//
// Build: clang++ -std=c++17 -g -O1 -fsanitize=fuzzer,address,undefined -I include
//        -I /usr/include/eigen3 -I /usr/include/liblzf tests/fuzz/fuzz_ply.cpp src/io/*.cpp -llzf
// Run:   ./fuzz_ply tests/fuzz/corpus/ply -max_len=65536 -timeout=5 -rss_limit_mb=1024

#include <cstdint>
#include <cstdlib>
#include <string>

#include "surfgrasp/io/cloud.hpp"
#include "surfgrasp/io/pcd.hpp"
#include "surfgrasp/io/ply.hpp"

namespace {

void require(bool ok) {
  if (!ok) std::abort();
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using surfgrasp::io::Cloud;
  using surfgrasp::io::Encoding;
  const std::string name = "fuzz.ply";
  Cloud c;
  c.width = 77;  // sentinel: must survive a rejection
  const surfgrasp::io::IoResult r = surfgrasp::io::read_ply_buffer(data, size, name, c);
  if (!r) {
    require(r.message.compare(0, name.size() + 2, name + ": ") == 0);
    require(c.width == 77 && c.fields.empty() && c.data.empty());
    return 0;
  }
  require(c.has_xyz());
  require(c.height == 1);
  require(c.data.size() == c.size() * c.point_size());
  require(c.xyz<double>().cols() == static_cast<Eigen::Index>(c.size()));
  for (const Encoding enc : {Encoding::binary, Encoding::binary_compressed}) {
    std::string bytes;
    require(static_cast<bool>(surfgrasp::io::write_pcd_buffer(c, enc, bytes)));
    Cloud back;
    require(static_cast<bool>(surfgrasp::io::read_pcd_buffer(
        reinterpret_cast<const std::uint8_t*>(bytes.data()), bytes.size(), "rt.pcd", back)));
    require(back == c);
  }
  return 0;
}
