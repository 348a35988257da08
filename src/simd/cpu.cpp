// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: 2026 surfgrasp contributors
#include "cpu.hpp"

namespace surfgrasp::simd {
namespace {

Isa detect() noexcept {
#if defined(__x86_64__) && (defined(__GNUC__) || defined(__clang__))
  __builtin_cpu_init();
  if (__builtin_cpu_supports("avx2")) return Isa::avx2;
  if (__builtin_cpu_supports("avx")) return Isa::avx;
#endif
  return Isa::scalar;
}

}  // namespace

Isa isa() noexcept {
  static const Isa best = detect();
  return best;
}

}  // namespace surfgrasp::simd
