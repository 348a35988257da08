// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: 2026 surfgrasp contributors
#pragma once

/// @file
/// PLY (Stanford polygon format) reading: `format ascii 1.0`, `binary_little_endian 1.0` and
/// `binary_big_endian 1.0`. The scalar properties of element `vertex` become Cloud fields, in
/// order: char/int8 -> I 1, uchar/uint8 -> U 1, short/int16 -> I 2, ushort/uint16 -> U 2,
/// int/int32 -> I 4, uint/uint32 -> U 4, float/float32 -> F 4, double/float64 -> F 8, each with
/// count 1, stored little-endian. Other elements (faces with list properties, edges, ...) are
/// parsed and skipped, whether they come before or after `vertex`. Comments and obj_info lines
/// are ignored.
///
/// The cloud is unorganized (width = vertex count, height = 1) with the default viewpoint.
/// Errors follow the PCD reader's rules: rejected whole, with the file, the reason and where.

#include <cstddef>
#include <cstdint>
#include <string>

#include "surfgrasp/io/cloud.hpp"

namespace surfgrasp::io {

/// Read a PLY file.
/// @param path  the file; error messages start with it
/// @param out   receives the vertices; untouched on failure
/// @return ok, or the reason the file was rejected
/// @note Requires vertex properties x, y and z. A list property inside `vertex` is rejected
/// (it has no Cloud field form).
IoResult read_ply(const std::string& path, Cloud& out);

/// Read PLY data from memory.
/// @param bytes  the file's content (need not be NUL-terminated); may be null when `n == 0`
/// @param n      number of bytes
/// @param name   names the data in error messages (usually the file name)
/// @param out    receives the vertices; untouched on failure
IoResult read_ply_buffer(const std::uint8_t* bytes,
                         std::size_t n,
                         const std::string& name,
                         Cloud& out);

}  // namespace surfgrasp::io
