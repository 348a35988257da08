// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: 2026 surfgrasp contributors
#pragma once

/// @file
/// Cloud: the owning, file-level point cloud that the PCD and PLY readers fill and the PCD
/// writer saves. It keeps every field of a file, in file order, as packed little-endian records
/// (the PCD binary layout), so that a file round-trips byte for byte. Algorithms do not take a
/// Cloud: take `xyz<Scalar>()` and view it with `make_point_span`.

#include <array>
#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include "surfgrasp/core/point_span.hpp"
#include "surfgrasp/core/types.hpp"

namespace surfgrasp::io {

/// One field (PCD) or vertex property (PLY) of a point record.
struct Field {
  std::string name;  ///< field name as in the file (`x`, `normal_x`, `rgba`, PCL padding `_`, ...)
  char type = 'F';   ///< 'F' floating point, 'I' signed integer, 'U' unsigned integer
  int size = 4;      ///< bytes per component: 1, 2, 4 or 8 ('F': 4 or 8 only)
  int count = 1;     ///< components per point, >= 1 (e.g. 33 for an FPFH histogram)

  /// Bytes this field takes in one record: `size * count`.
  std::size_t bytes() const noexcept {
    return static_cast<std::size_t>(size) * static_cast<std::size_t>(count);
  }
};

/// Largest `Field::count` the readers, the writer and add_field accept (2^24): far above any
/// real descriptor (FPFH 33, VFH 308, SHOT 352), and small enough that record sizes cannot
/// overflow.
inline constexpr int max_field_count = 1 << 24;

/// Fields are equal when name, type, size and count are.
bool operator==(const Field& a, const Field& b) noexcept;
/// Negation of `operator==`.
inline bool operator!=(const Field& a, const Field& b) noexcept { return !(a == b); }

/// True when (type, size) is one of F4 F8 I1 I2 I4 I8 U1 U2 U4 U8.
bool valid_field_type(char type, int size) noexcept;

/// The encoding of a PCD file's point data (its `DATA` line).
enum class Encoding {
  ascii,              ///< one text line per point
  binary,             ///< packed little-endian records
  binary_compressed,  ///< LZF-compressed, stored field by field (structure of arrays)
};

/// An owning point cloud with an arbitrary record layout.
///
/// Invariant of a valid cloud (what the readers produce and the writer checks):
/// every field has a valid type/size and count >= 1, and
/// `data.size() == size() * point_size()`.
struct Cloud {
  std::vector<Field> fields;  ///< in file order
  std::uint32_t width = 0;    ///< points per row (all points when unorganized)
  std::uint32_t height = 1;   ///< rows; > 1 means organized (row-major, width columns)
  std::array<double, 7> viewpoint{0, 0, 0, 1, 0, 0, 0};  ///< sensor pose: tx ty tz qw qx qy qz
  std::vector<std::uint8_t> data;  ///< size() records of point_size() bytes, little-endian

  /// Bytes per record: the sum of `Field::bytes()` over the fields.
  std::size_t point_size() const noexcept;
  /// Number of points: `width * height`. Every cloud a reader returns or a writer accepts has it
  /// within std::size_t (they count in 64 bits and refuse more: a 32-bit target's limit).
  std::size_t size() const noexcept {
    return static_cast<std::size_t>(width) * static_cast<std::size_t>(height);
  }
  /// True when the cloud is an image-like grid (`height > 1`).
  bool organized() const noexcept { return height > 1; }
  /// Index of the first field called `name` in `fields`, or -1 when absent.
  int field_index(std::string_view name) const noexcept;
  /// Byte offset of field `index` inside a record. @pre 0 <= index < fields.size()
  std::size_t field_offset(int index) const noexcept;
  /// True when fields `x`, `y` and `z` exist.
  bool has_xyz() const noexcept;
  /// True when fields `normal_x`, `normal_y` and `normal_z` exist.
  bool has_normals() const noexcept;

  /// The points as a 3xN matrix (component 0 of `x`, `y`, `z`, converted to `Scalar`), N = size(),
  /// in record order. NaN points stay NaN columns, so organized clouds keep their grid.
  /// @note Returns a 3x0 matrix when `has_xyz()` is false. Allocates the result.
  template <class Scalar>
  Matrix3X<Scalar> xyz() const;

  /// The normals (`normal_x`, `normal_y`, `normal_z`) as a 3xN matrix, like `xyz()`.
  /// @note Returns a 3x0 matrix when `has_normals()` is false.
  template <class Scalar>
  Matrix3X<Scalar> normals() const;

  /// Component `component` of numeric field `field` for every point, converted to double.
  /// @note Returns an empty vector when the field is absent or `component` is out of range.
  /// 64-bit integers above 2^53 in magnitude lose precision in the conversion.
  std::vector<double> values(std::string_view field, int component = 0) const;
};

/// Clouds are equal when fields, width, height, viewpoint and data are all equal
/// (viewpoint compared with `==`, data byte for byte).
bool operator==(const Cloud& a, const Cloud& b) noexcept;
/// Negation of `operator==`.
inline bool operator!=(const Cloud& a, const Cloud& b) noexcept { return !(a == b); }

/// Build a cloud of fields `x y z` from points: type F 4 for float input, F 8 for double input.
/// @param points  the points, one per column; NaN points are kept
/// @param width   points per row; 0 means all points in one row (unorganized)
/// @param height  rows (>= 1)
/// @note When `width * height != points.cols()` the cloud is made unorganized
/// (width = N, height = 1). The viewpoint is the identity pose at the origin.
template <class Scalar>
Cloud make_cloud(PointSpan<Scalar> points, std::uint32_t width = 0, std::uint32_t height = 1);

/// Append a field to every record of `cloud`. The field's type and size follow `T`
/// (float F4, double F8, std::int8_t..std::int64_t I1..I8, std::uint8_t..std::uint64_t U1..U8).
/// @param cloud   a valid cloud (see Cloud's invariant)
/// @param name    new field name: non-empty, no white space, not already present (except `_`)
/// @param values  `cloud.size() * count` values, point-major (point 0's components first)
/// @param count   components per point, 1 to max_field_count
/// @return Status::ok, or Status::invalid_argument (and `cloud` unchanged) when a
///         precondition fails.
/// @note Allocates a new record buffer.
template <class T>
[[nodiscard]] Status add_field(Cloud& cloud,
                               const std::string& name,
                               Span<const T> values,
                               int count = 1);

/// Outcome of a file operation: `ok`, or a message `"<file>: <reason> <where>"`, e.g.
/// `"milk.pcd: truncated binary data: expected 164448 bytes after the header, found 1000"`.
struct [[nodiscard]] IoResult {
  bool ok = true;       ///< true on success
  std::string message;  ///< empty on success; starts with the file name and ": " on failure
  /// True on success.
  explicit operator bool() const noexcept { return ok; }
};

/// Read a PCD or PLY file: chosen by the extension `.pcd` / `.ply` (any case), otherwise by the
/// first bytes (`ply` for PLY; `#`, `VERSION` or `FIELDS` for PCD).
/// @param path  file to read; error messages start with it
/// @param out   receives the cloud; untouched on failure
IoResult read_cloud(const std::string& path, Cloud& out);

/// In-memory form of `read_cloud`: `name` picks the format by extension like a path, and names
/// the data in error messages.
IoResult read_cloud_buffer(const std::uint8_t* bytes,
                           std::size_t n,
                           const std::string& name,
                           Cloud& out);

/// The most read from a file that is not a regular file (a pipe, a device, a FIFO): 256 MiB (a
/// 640x480 frame is 5-12 MB as PCD). Reading one holds at most 1.5 times this while it grows.
inline constexpr std::size_t kMaxStreamBytes = std::size_t(256) << 20;

/// @cond explicit instantiations (defined in src/io/cloud.cpp)
extern template Matrix3X<float> Cloud::xyz<float>() const;
extern template Matrix3X<double> Cloud::xyz<double>() const;
extern template Matrix3X<float> Cloud::normals<float>() const;
extern template Matrix3X<double> Cloud::normals<double>() const;
extern template Cloud make_cloud<float>(PointSpan<float>, std::uint32_t, std::uint32_t);
extern template Cloud make_cloud<double>(PointSpan<double>, std::uint32_t, std::uint32_t);
extern template Status add_field<float>(Cloud&, const std::string&, Span<const float>, int);
extern template Status add_field<double>(Cloud&, const std::string&, Span<const double>, int);
extern template Status add_field<std::int8_t>(Cloud&,
                                              const std::string&,
                                              Span<const std::int8_t>,
                                              int);
extern template Status add_field<std::int16_t>(Cloud&,
                                               const std::string&,
                                               Span<const std::int16_t>,
                                               int);
extern template Status add_field<std::int32_t>(Cloud&,
                                               const std::string&,
                                               Span<const std::int32_t>,
                                               int);
extern template Status add_field<std::int64_t>(Cloud&,
                                               const std::string&,
                                               Span<const std::int64_t>,
                                               int);
extern template Status add_field<std::uint8_t>(Cloud&,
                                               const std::string&,
                                               Span<const std::uint8_t>,
                                               int);
extern template Status add_field<std::uint16_t>(Cloud&,
                                                const std::string&,
                                                Span<const std::uint16_t>,
                                                int);
extern template Status add_field<std::uint32_t>(Cloud&,
                                                const std::string&,
                                                Span<const std::uint32_t>,
                                                int);
extern template Status add_field<std::uint64_t>(Cloud&,
                                                const std::string&,
                                                Span<const std::uint64_t>,
                                                int);
/// @endcond

}  // namespace surfgrasp::io
