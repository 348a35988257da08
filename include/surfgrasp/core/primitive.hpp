// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: 2026 surfgrasp contributors
#pragma once

/// @file
/// The three primitive classes an object cluster is classified into (Jain & Argall, Sec. IV).

#include <cstdint>
#include <string_view>

namespace surfgrasp {

enum class PrimitiveClass : std::uint8_t { box = 0, cylinder = 1, sphere = 2 };
inline constexpr int kPrimitiveClassCount = 3;

constexpr const char* to_string(PrimitiveClass c) noexcept {
  switch (c) {
    case PrimitiveClass::box: return "box";
    case PrimitiveClass::cylinder: return "cylinder";
    case PrimitiveClass::sphere: return "sphere";
  }
  return "unknown";
}

/// Parse "box" / "cylinder" / "sphere"; false for anything else.
constexpr bool parse_primitive_class(std::string_view s, PrimitiveClass& out) noexcept {
  for (int c = 0; c < kPrimitiveClassCount; ++c)
    if (s == to_string(static_cast<PrimitiveClass>(c))) {
      out = static_cast<PrimitiveClass>(c);
      return true;
    }
  return false;
}

}  // namespace surfgrasp
