// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: 2026 surfgrasp contributors
//
// The Cloud type, the helpers the PCD and PLY readers share (number parsing and printing, file
// loading), and the format dispatch of read_cloud.

#include "surfgrasp/io/cloud.hpp"

#include <sys/stat.h>

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <limits>
#include <system_error>
#include <type_traits>

#include "surfgrasp/io/pcd.hpp"
#include "surfgrasp/io/ply.hpp"
#include "text.hpp"

namespace surfgrasp::io {

namespace {

constexpr bool host_is_big_endian() {
#if defined(__BYTE_ORDER__) && defined(__ORDER_BIG_ENDIAN__) && \
    __BYTE_ORDER__ == __ORDER_BIG_ENDIAN__
  return true;
#else
  return false;
#endif
}

// Load a T stored little-endian at p (any alignment).
template <class T>
T load_le(const std::uint8_t* p) noexcept {
  T v;
  if constexpr (host_is_big_endian()) {
    std::uint8_t tmp[sizeof(T)];
    for (std::size_t i = 0; i < sizeof(T); ++i) tmp[i] = p[sizeof(T) - 1 - i];
    std::memcpy(&v, tmp, sizeof(T));
  } else {
    std::memcpy(&v, p, sizeof(T));
  }
  return v;
}

// Store v little-endian at p (any alignment).
template <class T>
void store_le(std::uint8_t* p, T v) noexcept {
  if constexpr (host_is_big_endian()) {
    std::uint8_t tmp[sizeof(T)];
    std::memcpy(tmp, &v, sizeof(T));
    for (std::size_t i = 0; i < sizeof(T); ++i) p[i] = tmp[sizeof(T) - 1 - i];
  } else {
    std::memcpy(p, &v, sizeof(T));
  }
}

// Value at p of type (type, size), converted to double. (type, size) must be valid.
double load_as_double(const std::uint8_t* p, char type, int size) noexcept {
  switch (type) {
    case 'F':
      return size == 4 ? static_cast<double>(load_le<float>(p)) : load_le<double>(p);
    case 'I':
      switch (size) {
        case 1:
          return load_le<std::int8_t>(p);
        case 2:
          return load_le<std::int16_t>(p);
        case 4:
          return load_le<std::int32_t>(p);
        default:
          return static_cast<double>(load_le<std::int64_t>(p));
      }
    default:
      switch (size) {
        case 1:
          return load_le<std::uint8_t>(p);
        case 2:
          return load_le<std::uint16_t>(p);
        case 4:
          return load_le<std::uint32_t>(p);
        default:
          return static_cast<double>(load_le<std::uint64_t>(p));
      }
  }
}

// Value at p converted to Scalar; float fields convert to float without a detour via double.
template <class Scalar>
Scalar load_as(const std::uint8_t* p, char type, int size) noexcept {
  if (type == 'F' && size == 4) return static_cast<Scalar>(load_le<float>(p));
  return static_cast<Scalar>(load_as_double(p, type, size));
}

template <class Scalar>
Matrix3X<Scalar> gather3(const Cloud& c, const char* nx, const char* ny, const char* nz) {
  const int idx[3] = {c.field_index(nx), c.field_index(ny), c.field_index(nz)};
  if (idx[0] < 0 || idx[1] < 0 || idx[2] < 0) return Matrix3X<Scalar>(3, 0);
  const std::size_t n = c.size();
  const std::size_t stride = c.point_size();
  Matrix3X<Scalar> m(3, static_cast<Eigen::Index>(n));
  if (n == 0) return m;
  if (c.data.size() < n * stride) {
    // Not a valid cloud; give NaN rather than reading past the buffer.
    m.setConstant(std::numeric_limits<Scalar>::quiet_NaN());
    return m;
  }
  for (int k = 0; k < 3; ++k) {
    const Field& f = c.fields[static_cast<std::size_t>(idx[k])];
    const std::uint8_t* p = c.data.data() + c.field_offset(idx[k]);
    for (std::size_t i = 0; i < n; ++i, p += stride) {
      m(k, static_cast<Eigen::Index>(i)) = load_as<Scalar>(p, f.type, f.size);
    }
  }
  return m;
}

template <class T>
constexpr char type_char() {
  return std::is_floating_point_v<T> ? 'F' : (std::is_signed_v<T> ? 'I' : 'U');
}

bool ends_with_ci(const std::string& s, const char* suffix) {
  const std::size_t n = std::strlen(suffix);
  if (s.size() < n) return false;
  for (std::size_t i = 0; i < n; ++i) {
    const auto a = static_cast<unsigned char>(s[s.size() - n + i]);
    if (std::tolower(a) != static_cast<unsigned char>(suffix[i])) return false;
  }
  return true;
}

bool starts_with(const std::uint8_t* bytes, std::size_t n, const char* prefix) {
  const std::size_t k = std::strlen(prefix);
  return n >= k && std::memcmp(bytes, prefix, k) == 0;
}

template <class Int>
detail::ParseStatus parse_int(std::string_view t, std::uint8_t* out) noexcept {
  using Wide = std::conditional_t<std::is_signed_v<Int>, long long, unsigned long long>;
  bool negative = false;
  if (!t.empty() && (t.front() == '+' || t.front() == '-')) {
    negative = t.front() == '-';
    t.remove_prefix(1);
  }
  // Digits only from here: from_chars would accept a second '-' for signed types.
  if (t.empty() || t.front() < '0' || t.front() > '9') return detail::ParseStatus::unparsable;
  unsigned long long magnitude = 0;
  const auto r = std::from_chars(t.data(), t.data() + t.size(), magnitude, 10);
  if (r.ptr != t.data() + t.size()) return detail::ParseStatus::unparsable;
  if (r.ec == std::errc::result_out_of_range) return detail::ParseStatus::out_of_range;
  if (r.ec != std::errc()) return detail::ParseStatus::unparsable;
  Wide w = 0;
  if constexpr (std::is_signed_v<Int>) {
    constexpr unsigned long long max_neg =
        static_cast<unsigned long long>(std::numeric_limits<long long>::max()) + 1;
    if (magnitude > (negative ? max_neg : max_neg - 1)) return detail::ParseStatus::out_of_range;
    w = negative ? static_cast<Wide>(0 - magnitude) : static_cast<Wide>(magnitude);
  } else {
    if (negative && magnitude != 0) return detail::ParseStatus::out_of_range;
    w = magnitude;
  }
  if (w < static_cast<Wide>(std::numeric_limits<Int>::min()) ||
      w > static_cast<Wide>(std::numeric_limits<Int>::max())) {
    return detail::ParseStatus::out_of_range;
  }
  store_le<Int>(out, static_cast<Int>(w));
  return detail::ParseStatus::ok;
}

// For a decimal literal that from_chars found out of range: true when its magnitude is below 1
// (underflow), false when above (overflow). Estimates the decimal exponent of the first
// significant digit from the digits and the saturated exponent part.
bool literal_below_one(std::string_view t) noexcept {
  std::size_t i = 0;
  if (i < t.size() && (t[i] == '+' || t[i] == '-')) ++i;
  long long magnitude = 0;  // decimal exponent of the first significant digit, plus one
  bool significant = false;
  bool fraction = false;
  for (; i < t.size() && t[i] != 'e' && t[i] != 'E'; ++i) {
    const char c = t[i];
    if (c == '.') {
      fraction = true;
    } else if (!fraction) {
      if (c != '0' || significant) {
        significant = true;
        ++magnitude;
      }
    } else if (!significant) {
      if (c != '0') {
        significant = true;
      } else {
        --magnitude;
      }
    }
  }
  long long exponent = 0;
  if (i < t.size()) {
    ++i;
    bool neg = false;
    if (i < t.size() && (t[i] == '+' || t[i] == '-')) neg = t[i++] == '-';
    for (; i < t.size(); ++i) {
      if (exponent < 1000000) exponent = exponent * 10 + (t[i] - '0');
    }
    if (neg) exponent = -exponent;
  }
  return magnitude + exponent <= 0;
}

template <class Real>
detail::ParseStatus parse_real(std::string_view t, std::uint8_t* out) noexcept {
  const bool negative = !t.empty() && t.front() == '-';
  if (!t.empty() && t.front() == '+') t.remove_prefix(1);
  // A second sign ("+-1", "++1") is not a number; from_chars would take the '-'.
  if (t.empty() || t.front() == '+' || (!negative && t.front() == '-')) {
    return detail::ParseStatus::unparsable;
  }
  Real v = 0;
  const auto r = std::from_chars(t.data(), t.data() + t.size(), v, std::chars_format::general);
  if (r.ptr != t.data() + t.size()) return detail::ParseStatus::unparsable;
  if (r.ec == std::errc::result_out_of_range) {
    // Overflow is an error; underflow below the smallest subnormal rounds to signed zero,
    // as strtod does.
    if (!literal_below_one(t)) return detail::ParseStatus::out_of_range;
    v = negative ? -Real(0) : Real(0);
  } else if (r.ec != std::errc()) {
    return detail::ParseStatus::unparsable;
  }
  store_le<Real>(out, v);
  return detail::ParseStatus::ok;
}

template <class T>
void append_number(std::string& out, T v) {
  char buf[64];
  if constexpr (std::is_floating_point_v<T>) {
    if (std::isnan(v)) {
      out += "nan";
      return;
    }
  }
  const auto r = std::to_chars(buf, buf + sizeof(buf), v);
  out.append(buf, r.ptr);
}

}  // namespace

// ---------------------------------------------------------------------------------------------
// Field and Cloud

bool operator==(const Field& a, const Field& b) noexcept {
  return a.name == b.name && a.type == b.type && a.size == b.size && a.count == b.count;
}

bool valid_field_type(char type, int size) noexcept {
  switch (type) {
    case 'F':
      return size == 4 || size == 8;
    case 'I':
    case 'U':
      return size == 1 || size == 2 || size == 4 || size == 8;
    default:
      return false;
  }
}

std::size_t Cloud::point_size() const noexcept {
  std::size_t s = 0;
  for (const Field& f : fields) s += f.bytes();
  return s;
}

int Cloud::field_index(std::string_view name) const noexcept {
  for (std::size_t i = 0; i < fields.size(); ++i) {
    if (fields[i].name == name) return static_cast<int>(i);
  }
  return -1;
}

std::size_t Cloud::field_offset(int index) const noexcept {
  std::size_t off = 0;
  for (int i = 0; i < index && i < static_cast<int>(fields.size()); ++i) {
    off += fields[static_cast<std::size_t>(i)].bytes();
  }
  return off;
}

bool Cloud::has_xyz() const noexcept {
  return field_index("x") >= 0 && field_index("y") >= 0 && field_index("z") >= 0;
}

bool Cloud::has_normals() const noexcept {
  return field_index("normal_x") >= 0 && field_index("normal_y") >= 0 &&
         field_index("normal_z") >= 0;
}

template <class Scalar>
Matrix3X<Scalar> Cloud::xyz() const {
  surfgrasp::detail::check_scalar<Scalar>();
  return gather3<Scalar>(*this, "x", "y", "z");
}

template <class Scalar>
Matrix3X<Scalar> Cloud::normals() const {
  surfgrasp::detail::check_scalar<Scalar>();
  return gather3<Scalar>(*this, "normal_x", "normal_y", "normal_z");
}

std::vector<double> Cloud::values(std::string_view field, int component) const {
  const int idx = field_index(field);
  if (idx < 0) return {};
  const Field& f = fields[static_cast<std::size_t>(idx)];
  if (component < 0 || component >= f.count || !valid_field_type(f.type, f.size)) return {};
  const std::size_t n = size();
  const std::size_t stride = point_size();
  if (n == 0 || data.size() < n * stride) return {};
  std::vector<double> v(n);
  const std::uint8_t* p = data.data() + field_offset(idx) +
                          static_cast<std::size_t>(component) * static_cast<std::size_t>(f.size);
  for (std::size_t i = 0; i < n; ++i, p += stride) v[i] = load_as_double(p, f.type, f.size);
  return v;
}

bool operator==(const Cloud& a, const Cloud& b) noexcept {
  return a.fields == b.fields && a.width == b.width && a.height == b.height &&
         a.viewpoint == b.viewpoint && a.data == b.data;
}

template <class Scalar>
Cloud make_cloud(PointSpan<Scalar> points, std::uint32_t width, std::uint32_t height) {
  surfgrasp::detail::check_scalar<Scalar>();
  const auto n = static_cast<std::size_t>(points.cols());
  Cloud c;
  const int size = static_cast<int>(sizeof(Scalar));
  c.fields = {{"x", 'F', size, 1}, {"y", 'F', size, 1}, {"z", 'F', size, 1}};
  if (width == 0 || height == 0 ||
      static_cast<std::size_t>(width) * static_cast<std::size_t>(height) != n ||
      n > std::numeric_limits<std::uint32_t>::max()) {
    width = static_cast<std::uint32_t>(std::min<std::size_t>(n, 0xffffffffu));
    height = 1;
  }
  c.width = width;
  c.height = height;
  c.data.resize(c.size() * 3 * sizeof(Scalar));
  std::uint8_t* p = c.data.data();
  for (std::size_t i = 0; i < c.size(); ++i) {
    for (int k = 0; k < 3; ++k, p += sizeof(Scalar)) {
      store_le<Scalar>(p, points(k, static_cast<Eigen::Index>(i)));
    }
  }
  return c;
}

template <class T>
Status add_field(Cloud& cloud, const std::string& name, Span<const T> values, int count) {
  static_assert(std::is_arithmetic_v<T> && !std::is_same_v<T, bool>, "numeric field types only");
  if (!detail::valid_field_name(name) || count < 1 || count > max_field_count) {
    return Status::invalid_argument;
  }
  if (name != "_" && cloud.field_index(name) >= 0) return Status::invalid_argument;
  const std::size_t n = cloud.size();
  const std::size_t old_stride = cloud.point_size();
  if (cloud.data.size() != n * old_stride) return Status::invalid_argument;
  const std::size_t ucount = static_cast<std::size_t>(count);
  if (n != 0 && values.size() / n != ucount) return Status::invalid_argument;
  if (values.size() != n * ucount) return Status::invalid_argument;
  const std::size_t add = sizeof(T) * ucount;
  const std::size_t new_stride = old_stride + add;
  std::vector<std::uint8_t> data(n * new_stride);
  for (std::size_t i = 0; i < n; ++i) {
    std::uint8_t* dst = data.data() + i * new_stride;
    if (old_stride != 0) std::memcpy(dst, cloud.data.data() + i * old_stride, old_stride);
    for (std::size_t k = 0; k < ucount; ++k) {
      store_le<T>(dst + old_stride + k * sizeof(T), values[i * ucount + k]);
    }
  }
  cloud.fields.push_back({name, type_char<T>(), static_cast<int>(sizeof(T)), count});
  cloud.data = std::move(data);
  return Status::ok;
}

// ---------------------------------------------------------------------------------------------
// Shared reader helpers

namespace detail {

ParseStatus parse_value(std::string_view token, char type, int size, std::uint8_t* out) noexcept {
  switch (type) {
    case 'F':
      return size == 4 ? parse_real<float>(token, out) : parse_real<double>(token, out);
    case 'I':
      switch (size) {
        case 1:
          return parse_int<std::int8_t>(token, out);
        case 2:
          return parse_int<std::int16_t>(token, out);
        case 4:
          return parse_int<std::int32_t>(token, out);
        default:
          return parse_int<std::int64_t>(token, out);
      }
    default:
      switch (size) {
        case 1:
          return parse_int<std::uint8_t>(token, out);
        case 2:
          return parse_int<std::uint16_t>(token, out);
        case 4:
          return parse_int<std::uint32_t>(token, out);
        default:
          return parse_int<std::uint64_t>(token, out);
      }
  }
}

void append_value(std::string& out, const std::uint8_t* in, char type, int size) {
  switch (type) {
    case 'F':
      if (size == 4) {
        append_number(out, load_le<float>(in));
      } else {
        append_number(out, load_le<double>(in));
      }
      return;
    case 'I':
      switch (size) {
        case 1:
          append_number(out, static_cast<int>(load_le<std::int8_t>(in)));
          return;
        case 2:
          append_number(out, load_le<std::int16_t>(in));
          return;
        case 4:
          append_number(out, load_le<std::int32_t>(in));
          return;
        default:
          append_number(out, load_le<std::int64_t>(in));
          return;
      }
    default:
      switch (size) {
        case 1:
          append_number(out, static_cast<unsigned>(load_le<std::uint8_t>(in)));
          return;
        case 2:
          append_number(out, load_le<std::uint16_t>(in));
          return;
        case 4:
          append_number(out, load_le<std::uint32_t>(in));
          return;
        default:
          append_number(out, load_le<std::uint64_t>(in));
          return;
      }
  }
}

IoResult read_file(const std::string& path, std::vector<std::uint8_t>& bytes) {
  std::FILE* f = std::fopen(path.c_str(), "rb");
  if (f == nullptr) {
    const int err = errno;
    return {false, path + ": cannot open file: " + std::strerror(err)};
  }
  // A regular file is read whole, in one buffer of its size. Anything else (a pipe, a device
  // such as /dev/zero, a FIFO) has no size to trust: it is read up to io::kMaxStreamBytes and
  // refused beyond.
  struct stat st {};
  const bool known = fstat(fileno(f), &st) == 0;
  const bool regular = known && S_ISREG(st.st_mode);
  if (known && S_ISDIR(st.st_mode)) {
    std::fclose(f);
    return {false, path + ": is a folder, not a file"};
  }
  const std::size_t limit = regular ? std::numeric_limits<std::size_t>::max() : io::kMaxStreamBytes;
  std::vector<std::uint8_t> buf;
  if (regular) buf.reserve(static_cast<std::size_t>(st.st_size));
  std::uint8_t chunk[65536];
  for (;;) {
    const std::size_t got = std::fread(chunk, 1, sizeof(chunk), f);
    if (got > limit - buf.size()) {
      std::fclose(f);
      return {false, path + ": not a regular file, and longer than the " + std::to_string(io::kMaxStreamBytes >> 20) +
                         " MiB read from a pipe or a device"};
    }
    buf.insert(buf.end(), chunk, chunk + got);
    if (got < sizeof(chunk)) break;
  }
  const bool failed = std::ferror(f) != 0;
  const int err = errno;
  std::fclose(f);
  if (failed) return {false, path + ": read error: " + std::strerror(err)};
  bytes = std::move(buf);
  return {};
}

bool valid_field_name(std::string_view name) noexcept {
  if (name.empty()) return false;
  for (const char ch : name) {
    const auto u = static_cast<unsigned char>(ch);
    if (u <= 0x20 || u == 0x7f) return false;
  }
  return true;
}

int first_duplicate(const std::vector<std::string_view>& names) {
  std::vector<std::size_t> order(names.size());
  for (std::size_t i = 0; i < order.size(); ++i) order[i] = i;
  std::sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) {
    return names[a] != names[b] ? names[a] < names[b] : a < b;
  });
  std::size_t best = names.size();
  for (std::size_t k = 1; k < order.size(); ++k) {
    const std::size_t i = order[k];
    if (names[i] == names[order[k - 1]] && names[i] != "_" && i < best) best = i;
  }
  return best == names.size() ? -1 : static_cast<int>(best);
}

static bool is_blank(char c) noexcept {
  return c == ' ' || c == '\t' || c == '\r' || c == '\v' || c == '\f';
}

void split(std::string_view line, std::vector<std::string_view>& tokens) {
  tokens.clear();
  std::size_t i = 0;
  while (i < line.size()) {
    while (i < line.size() && is_blank(line[i])) ++i;
    const std::size_t start = i;
    while (i < line.size() && !is_blank(line[i])) ++i;
    if (i > start) tokens.push_back(line.substr(start, i - start));
  }
}

std::string quoted(std::string_view s) {
  constexpr std::size_t max_shown = 40;
  std::string q = "'";
  if (s.size() > max_shown) {
    q.append(s.substr(0, max_shown));
    q += "...";
  } else {
    q.append(s);
  }
  q += "'";
  for (char& c : q) {
    const auto u = static_cast<unsigned char>(c);
    if (u < 0x20 || u == 0x7f) c = '?';
  }
  return q;
}

std::string type_name(char type, int size) {
  std::string s(1, type);
  s += ' ';
  s += std::to_string(size);
  return s;
}

}  // namespace detail

// ---------------------------------------------------------------------------------------------
// Format dispatch

IoResult read_cloud_buffer(const std::uint8_t* bytes,
                           std::size_t n,
                           const std::string& name,
                           Cloud& out) {
  if (ends_with_ci(name, ".pcd")) return read_pcd_buffer(bytes, n, name, out);
  if (ends_with_ci(name, ".ply")) return read_ply_buffer(bytes, n, name, out);
  if (starts_with(bytes, n, "ply\n") || starts_with(bytes, n, "ply\r\n")) {
    return read_ply_buffer(bytes, n, name, out);
  }
  if (starts_with(bytes, n, "#") || starts_with(bytes, n, "VERSION") ||
      starts_with(bytes, n, "FIELDS")) {
    return read_pcd_buffer(bytes, n, name, out);
  }
  return {false, name +
                     ": unknown file format: not .pcd or .ply, and the content starts with "
                     "neither 'ply' nor a PCD header line"};
}

IoResult read_cloud(const std::string& path, Cloud& out) {
  std::vector<std::uint8_t> bytes;
  IoResult r = detail::read_file(path, bytes);
  if (!r) return r;
  return read_cloud_buffer(bytes.data(), bytes.size(), path, out);
}

template Matrix3X<float> Cloud::xyz<float>() const;
template Matrix3X<double> Cloud::xyz<double>() const;
template Matrix3X<float> Cloud::normals<float>() const;
template Matrix3X<double> Cloud::normals<double>() const;
template Cloud make_cloud<float>(PointSpan<float>, std::uint32_t, std::uint32_t);
template Cloud make_cloud<double>(PointSpan<double>, std::uint32_t, std::uint32_t);
template Status add_field<float>(Cloud&, const std::string&, Span<const float>, int);
template Status add_field<double>(Cloud&, const std::string&, Span<const double>, int);
template Status add_field<std::int8_t>(Cloud&, const std::string&, Span<const std::int8_t>, int);
template Status add_field<std::int16_t>(Cloud&, const std::string&, Span<const std::int16_t>, int);
template Status add_field<std::int32_t>(Cloud&, const std::string&, Span<const std::int32_t>, int);
template Status add_field<std::int64_t>(Cloud&, const std::string&, Span<const std::int64_t>, int);
template Status add_field<std::uint8_t>(Cloud&, const std::string&, Span<const std::uint8_t>, int);
template Status add_field<std::uint16_t>(Cloud&,
                                         const std::string&,
                                         Span<const std::uint16_t>,
                                         int);
template Status add_field<std::uint32_t>(Cloud&,
                                         const std::string&,
                                         Span<const std::uint32_t>,
                                         int);
template Status add_field<std::uint64_t>(Cloud&,
                                         const std::string&,
                                         Span<const std::uint64_t>,
                                         int);

}  // namespace surfgrasp::io
