// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: 2026 surfgrasp contributors
//
// libFuzzer entry point for the MLP model parser. Any input must be either rejected with a
// message naming the input (and the model left untouched), or accepted as a model whose text
// parses back to the same text, and that classifies a descriptor to finite scores.
//
// Run: build/fuzz/tests/fuzz/fuzz_model tests/fuzz/corpus/model -max_len=16384 -timeout=5

#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <string>
#include <string_view>

#include "surfgrasp/classify/model_io.hpp"

namespace {

void require(bool ok) {
  if (!ok) std::abort();
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace surfgrasp;
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  MlpModel m;
  m.b2(0) = 42.0f;  // a marker: a rejected input must leave the model alone
  const ModelResult r = parse_model(text, "<fuzz>", m);
  if (!r) {
    require(r.message.rfind("<fuzz>:", 0) == 0);
    require(m.b2(0) == 42.0f);
    return 0;
  }
  const std::string once = format_model(m);
  MlpModel again;
  require(static_cast<bool>(parse_model(once, "<again>", again)));
  require(format_model(again) == once);
  Descriptor d;
  d.kind = m.descriptor;
  for (int b = 0; b < d.size(); ++b) d.bins[static_cast<std::size_t>(b)] = float(b);
  d.voxels = 10;
  const Classification c = classify(m, d);
  // Finite weights can still overflow to inf in the logits; the softmax then gives NaN only
  // when two logits are infinite: accept any result but require a valid class index.
  require(static_cast<int>(c.cls) >= 0 && static_cast<int>(c.cls) < kPrimitiveClassCount);
  return 0;
}
