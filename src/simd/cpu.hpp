// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: 2026 surfgrasp contributors
#pragma once

// The one place that asks the CPU what it can do. Internal (src/ only, not installed).
//
// Every hand-vectorised kernel of the library lives in this directory, as one small named function
// with a plain C++ specification beside it (namespace `scalar`). The algorithms call the dispatching
// form, which runs the wide version where `isa()` allows and the specification otherwise; the kernel
// tests (tests/simd/) compare the two.

namespace surfgrasp::simd {

enum class Isa { scalar = 0, avx = 1, avx2 = 2 };

/// The widest instruction set the kernels may use on this CPU: checked once, on first use. Always
/// `scalar` off x86-64.
Isa isa() noexcept;

inline bool has(Isa want) noexcept { return static_cast<int>(isa()) >= static_cast<int>(want); }

}  // namespace surfgrasp::simd
