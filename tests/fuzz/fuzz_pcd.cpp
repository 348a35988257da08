// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: 2026 surfgrasp contributors
//
// libFuzzer entry point for the PCD reader. Any input must be either rejected with a message
// naming the input, or accepted as a valid cloud that the writer re-encodes, in every encoding,
// into bytes that read back to the same cloud (ascii: same text again).
//
// Build: clang++ -std=c++17 -g -O1 -fsanitize=fuzzer,address,undefined -I include
//        -I /usr/include/eigen3 -I /usr/include/liblzf tests/fuzz/fuzz_pcd.cpp src/io/*.cpp -llzf
// Run:   ./fuzz_pcd tests/fuzz/corpus/pcd -max_len=65536 -timeout=5 -rss_limit_mb=1024

#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <string>

#include "surfgrasp/io/cloud.hpp"
#include "surfgrasp/io/pcd.hpp"

namespace {

using surfgrasp::io::Cloud;
using surfgrasp::io::Encoding;
using surfgrasp::io::IoResult;

void require(bool ok) {
  if (!ok) std::abort();
}

// Equal, counting NaN viewpoint entries as equal to each other.
bool same(const Cloud& a, const Cloud& b) {
  for (std::size_t i = 0; i < a.viewpoint.size(); ++i) {
    const double x = a.viewpoint[i], y = b.viewpoint[i];
    if (!(x == y || (std::isnan(x) && std::isnan(y)))) return false;
  }
  return a.fields == b.fields && a.width == b.width && a.height == b.height && a.data == b.data;
}

IoResult read(const std::string& s, Cloud& c) {
  return surfgrasp::io::read_pcd_buffer(reinterpret_cast<const std::uint8_t*>(s.data()), s.size(),
                                        "rt.pcd", c);
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string name = "fuzz.pcd";
  Cloud c;
  c.width = 77;  // sentinel: must survive a rejection
  const IoResult r = surfgrasp::io::read_pcd_buffer(data, size, name, c);
  if (!r) {
    require(r.message.compare(0, name.size() + 2, name + ": ") == 0);
    require(c.width == 77 && c.fields.empty() && c.data.empty());
    return 0;
  }
  require(r.message.empty());
  require(c.data.size() == c.size() * c.point_size());
  (void)c.xyz<float>();
  (void)c.normals<double>();
  for (const Encoding enc : {Encoding::ascii, Encoding::binary, Encoding::binary_compressed}) {
    std::string bytes;
    require(static_cast<bool>(surfgrasp::io::write_pcd_buffer(c, enc, bytes)));
    Cloud back;
    require(static_cast<bool>(read(bytes, back)));
    if (enc == Encoding::ascii) {
      // ascii has one spelling of NaN, so compare the re-encoded text instead.
      std::string again;
      require(static_cast<bool>(surfgrasp::io::write_pcd_buffer(back, enc, again)));
      require(again == bytes);
      require(back.fields == c.fields && back.width == c.width && back.height == c.height);
    } else {
      require(same(back, c));
    }
  }
  return 0;
}
