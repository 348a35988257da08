// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: 2026 surfgrasp contributors
#pragma once

/// @file
/// PCD (Point Cloud Data, PCL's format) reading and writing: versions 0.7, 0.6 and 0.5;
/// DATA ascii, binary and binary_compressed; any field layout of types F4 F8 I1 I2 I4 I8
/// U1 U2 U4 U8 with any count, including PCL's padding fields named `_`.
///
/// A malformed file is rejected whole with a message naming the file, the reason and where
/// (header line, data line and point, or byte offset); the output cloud is then left untouched.
/// Sizes in the header are checked against the bytes actually present before anything is
/// allocated. A valid cloud written in any encoding reads back equal (`operator==`); see
/// docs/io.md for the exact rules (NaN payloads in ascii).

#include <cstddef>
#include <cstdint>
#include <string>

#include "surfgrasp/io/cloud.hpp"

namespace surfgrasp::io {

/// Read a PCD file.
/// @param path  the file; error messages start with it
/// @param out   receives the cloud; untouched on failure
/// @return ok, or the reason the file was rejected
/// @note Reads the whole file into memory first.
IoResult read_pcd(const std::string& path, Cloud& out);

/// Read PCD data from memory.
/// @param bytes  the file's content (need not be NUL-terminated); may be null when `n == 0`
/// @param n      number of bytes
/// @param name   names the data in error messages (usually the file name)
/// @param out    receives the cloud; untouched on failure
IoResult read_pcd_buffer(const std::uint8_t* bytes,
                         std::size_t n,
                         const std::string& name,
                         Cloud& out);

/// Write a cloud as a PCD v0.7 file.
/// @param path   the file to create or replace
/// @param cloud  a valid cloud (see Cloud's invariant); field names must be non-empty and free
///               of white space
/// @param enc    data encoding
/// @return ok, or why the cloud could not be written (invalid cloud, I/O error)
/// @note The file is written to `path` directly; on an I/O error it may be left incomplete.
IoResult write_pcd(const std::string& path, const Cloud& cloud, Encoding enc);

/// Encode a cloud as PCD v0.7 into `out` (replaced).
/// @param cloud  as for write_pcd
/// @param enc    data encoding
/// @param out    receives the file's bytes; unchanged on failure
/// @param name   names the destination in error messages
/// @note binary_compressed is limited to clouds of at most 4 GiB of data (LZF's sizes are 32-bit).
IoResult write_pcd_buffer(const Cloud& cloud,
                          Encoding enc,
                          std::string& out,
                          const std::string& name = "<buffer>");

/// Name of an encoding as on a PCD `DATA` line: "ascii", "binary", "binary_compressed".
const char* to_string(Encoding enc) noexcept;

}  // namespace surfgrasp::io
