// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: 2026 surfgrasp contributors
#pragma once

/// @file
/// The MLP's text file (models/*.txt; docs/classification.md gives the format), and the shipped
/// models compiled into the library, so that an embedded user needs no file system.

#include <string>
#include <string_view>

#include "surfgrasp/classify/mlp.hpp"

namespace surfgrasp {

/// Outcome of reading a model: ok, or a message naming the file (or "<text>"), the line and the
/// reason.
struct ModelResult {
  bool ok = true;
  std::string message;
  explicit operator bool() const { return ok; }
};

/// Parse a model from its text. `name` is used in messages. Nothing is written to `out` unless
/// the whole text is valid.
ModelResult parse_model(std::string_view text, std::string_view name, MlpModel& out);
/// Read a model file.
ModelResult load_model(const std::string& path, MlpModel& out);
/// The text of a model (floats with 9 significant digits: parse_model gives the same floats back).
std::string format_model(const MlpModel& m);
/// Write a model file.
ModelResult save_model(const std::string& path, const MlpModel& m);

/// The shipped model for `kind` (models/grsd.txt, models/gpcsd.txt, compiled in), parsed once.
const MlpModel& builtin_model(DescriptorKind kind);
/// The shipped model's text.
std::string_view builtin_model_text(DescriptorKind kind);

}  // namespace surfgrasp
