// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: 2026 surfgrasp contributors
#pragma once
// Helpers that `describe`, `classify`, `train` and `render` share (classify_commands.cpp).

#include <string>

#include <nlohmann/json.hpp>

#include "commands.hpp"
#include "surfgrasp/descriptors/cluster_describer.hpp"

namespace surfgrasp::cli {

/// grsd or gpcsd, or a CommandError.
DescriptorKind parse_kind(const std::string& s);
/// `s` with the command line's descriptor options applied.
DescriptorSettings settings_from(const DescriptorOptions& o, DescriptorSettings s);
nlohmann::json settings_json(const DescriptorSettings& s);
/// "97.25 %".
std::string pct(double f);
/// The folder part of `path` ("" when it has none).
std::string dirname_of(const std::string& path);
/// A normalised confusion matrix as a picture (rows: true class, columns: predicted).
void confusion_png(const std::string& path, const std::string& title, const double conf[3][3]);

}  // namespace surfgrasp::cli
