// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: 2026 surfgrasp contributors
#pragma once

// Text and file helpers shared by the cloud readers and writers (PCD, PLY) and the simulator's
// mesh and manifest readers. Internal: not installed.

#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include "surfgrasp/io/cloud.hpp"

namespace surfgrasp::io::detail {

/// Outcome of parsing one text token.
enum class ParseStatus : std::uint8_t {
  ok,            ///< the value was stored
  unparsable,    ///< the token is not a number of the field's kind
  out_of_range,  ///< the number does not fit the field's type
};

/// Parse `token` as one value of type (`type`, `size`) and store it little-endian at `out`
/// (`size` bytes). Floating types accept decimal and exponent forms, `nan`, `inf` (any case,
/// optional sign); values that underflow become signed zero. Integer types accept an optional
/// sign and decimal digits only.
ParseStatus parse_value(std::string_view token, char type, int size, std::uint8_t* out) noexcept;

/// Append the text form of the little-endian value at `in` to `out`: integers in decimal,
/// floats as the shortest text that reads back to the same value, NaN as `nan`.
void append_value(std::string& out, const std::uint8_t* in, char type, int size);

/// Read a whole file into `bytes`. On failure returns a message naming `path` and the reason. A
/// regular file is read in one buffer of its size; anything else is read up to kMaxStreamBytes
/// and refused beyond (reading /dev/zero ends with an error, not with all of memory).
IoResult read_file(const std::string& path, std::vector<std::uint8_t>& bytes);

/// Human-readable type, e.g. "F 4".
std::string type_name(char type, int size);

/// True when `name` can be a field name: non-empty, no white space or control characters.
bool valid_field_name(std::string_view name) noexcept;

/// Index of the first name in `names` equal to an earlier one, or -1 when all are distinct.
/// The PCL padding name `_` may repeat. O(n log n).
int first_duplicate(const std::vector<std::string_view>& names);

/// Split `line` into tokens separated by spaces, tabs, CR, VT or FF (reuses `tokens`).
void split(std::string_view line, std::vector<std::string_view>& tokens);

/// `s` in single quotes for a message: cut after 40 characters, control characters as '?'.
std::string quoted(std::string_view s);

/// Reads a byte buffer line by line; lines are counted from 1.
class LineReader {
 public:
  /// Read `n` bytes at `bytes` (not owned).
  LineReader(const std::uint8_t* bytes, std::size_t n) noexcept
      : text_(reinterpret_cast<const char*>(bytes), n) {}

  /// The next line without its '\n' and a trailing '\r'; false at the end of the buffer.
  bool next(std::string_view& line) noexcept {
    if (pos_ >= text_.size()) return false;
    const std::size_t end = text_.find('\n', pos_);
    const std::size_t stop = end == std::string_view::npos ? text_.size() : end;
    line = text_.substr(pos_, stop - pos_);
    if (!line.empty() && line.back() == '\r') line.remove_suffix(1);
    pos_ = end == std::string_view::npos ? text_.size() : end + 1;
    ++line_;
    return true;
  }

  /// Number of the line last returned by next() (0 before the first).
  std::size_t line() const noexcept { return line_; }
  /// Byte offset of the first byte after the last line returned.
  std::size_t pos() const noexcept { return pos_; }
  /// Bytes not yet returned.
  std::size_t remaining() const noexcept { return text_.size() - pos_; }

 private:
  std::string_view text_;
  std::size_t pos_ = 0;
  std::size_t line_ = 0;
};

}  // namespace surfgrasp::io::detail
