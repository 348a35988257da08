// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: 2026 surfgrasp contributors
//
// PCD reader and writer. The reader parses the whole header first, checks every size against
// the bytes that are actually present, and only then allocates and decodes; every failure
// returns a message and leaves the caller's cloud alone.

#include "surfgrasp/io/pcd.hpp"

#include <lzf.h>

#include <array>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <limits>
#include <string_view>
#include <utility>
#include <vector>
#include "text.hpp"

namespace surfgrasp::io {

namespace {

// LZF's densest code is a 3-byte back-reference that expands to 264 bytes, so a block of C
// compressed bytes can never decompress to more than 88 * C bytes (liblzf's lzf_d.c). A header
// that claims more is lying, and is rejected before the output buffer is allocated.
constexpr std::uint64_t lzf_max_expansion = 88;

// The length an LZF stream decodes to, found by walking its codes without writing anything, or
// 0 when a code runs past the input, a back-reference points before the output's start, or the
// output would pass `limit`. A stream is a sequence of codes, each led by a control byte c:
// c < 32 is a literal run of c + 1 bytes that follow; otherwise the top three bits give a
// length L (7: L += the next byte) and the low five with the next byte an offset o, and the code
// copies L + 2 bytes from o + 1 bytes back in the output. This pass lets the reader allocate the
// output only for a stream that really fills it.
std::size_t lzf_decoded_size(const std::uint8_t* in, std::size_t n, std::size_t limit) noexcept {
  std::size_t ip = 0, out = 0;
  while (ip < n) {
    const unsigned ctrl = in[ip++];
    std::size_t len;
    if (ctrl < 32) {
      len = ctrl + 1u;
      if (len > n - ip) return 0;
      ip += len;
    } else {
      len = ctrl >> 5;
      if (len == 7) {
        if (ip >= n) return 0;
        len += in[ip++];
      }
      if (ip >= n) return 0;
      const std::size_t back = ((std::size_t(ctrl) & 0x1f) << 8) + in[ip++] + 1;
      if (back > out) return 0;
      len += 2;
    }
    if (len > limit - out) return 0;
    out += len;
  }
  return out;
}

using detail::LineReader;
using detail::quoted;
using detail::split;

std::string line_ref(std::size_t line) { return "on line " + std::to_string(line); }

template <class UInt>
bool parse_unsigned(std::string_view t, UInt& out) {
  std::uint8_t buf[8] = {};
  const char type = 'U';
  const int size = static_cast<int>(sizeof(UInt));
  if (detail::parse_value(t, type, size, buf) != detail::ParseStatus::ok) return false;
  std::uint64_t v = 0;
  for (int i = size - 1; i >= 0; --i) v = (v << 8) | buf[i];
  out = static_cast<UInt>(v);
  return true;
}

bool parse_double(std::string_view t, double& out) {
  std::uint8_t buf[8] = {};
  if (detail::parse_value(t, 'F', 8, buf) != detail::ParseStatus::ok) return false;
  std::uint64_t bits = 0;
  for (int i = 7; i >= 0; --i) bits = (bits << 8) | buf[i];
  std::memcpy(&out, &bits, sizeof(out));
  return true;
}

void put_u32_le(std::string& out, std::uint32_t v) {
  for (int i = 0; i < 4; ++i) out.push_back(static_cast<char>((v >> (8 * i)) & 0xffu));
}

std::uint32_t get_u32_le(const std::uint8_t* p) noexcept {
  return static_cast<std::uint32_t>(p[0]) | (static_cast<std::uint32_t>(p[1]) << 8) |
         (static_cast<std::uint32_t>(p[2]) << 16) | (static_cast<std::uint32_t>(p[3]) << 24);
}

// What the header said, with the line each keyword was on (0 = absent).
struct Header {
  std::vector<std::string_view> names;
  std::vector<std::string_view> sizes;
  std::vector<std::string_view> types;
  std::vector<std::string_view> counts;
  std::size_t version_line = 0, fields_line = 0, size_line = 0, type_line = 0, count_line = 0;
  std::size_t width_line = 0, height_line = 0, viewpoint_line = 0, points_line = 0;
  std::uint32_t width = 0, height = 1;
  std::uint64_t points = 0;
  std::array<double, 7> viewpoint{0, 0, 0, 1, 0, 0, 0};
  Encoding encoding = Encoding::ascii;
};

class PcdReader {
 public:
  PcdReader(const std::uint8_t* bytes, std::size_t n, const std::string& name)
      : bytes_(bytes), name_(name), lines_(bytes, n) {}

  IoResult read(Cloud& out) {
    Header h;
    if (!parse_header(h)) return error_;
    Cloud c;
    if (!build_layout(h, c)) return error_;
    const std::size_t ps = c.point_size();
    // In 64 bits: width * height alone overflows a 32-bit size_t (armhf).
    const std::uint64_t points = std::uint64_t{c.width} * std::uint64_t{c.height};
    std::uint64_t total = 0;
    if (__builtin_mul_overflow(points, std::uint64_t{ps}, &total) || total > std::numeric_limits<std::size_t>::max()) {
      return fail("data size overflows: " + std::to_string(points) + " points of " + std::to_string(ps) + " bytes");
    }
    bool ok = false;
    switch (h.encoding) {
      case Encoding::ascii:
        ok = read_ascii(c);
        break;
      case Encoding::binary:
        ok = read_binary(c, static_cast<std::size_t>(total));
        break;
      case Encoding::binary_compressed:
        ok = read_compressed(c, static_cast<std::size_t>(total));
        break;
    }
    if (!ok) return error_;
    out = std::move(c);
    return {};
  }

 private:
  bool fail_bool(std::string reason) {
    error_ = fail(std::move(reason));
    return false;
  }
  IoResult fail(std::string reason) const { return {false, name_ + ": " + reason}; }

  bool parse_header(Header& h) {
    std::string_view line;
    std::vector<std::string_view> tok;
    while (lines_.next(line)) {
      const std::size_t ln = lines_.line();
      split(line, tok);
      if (tok.empty() || tok[0].front() == '#') continue;
      const std::string_view key = tok[0];
      const std::size_t nargs = tok.size() - 1;
      auto once = [&](std::size_t& seen) {
        if (seen != 0) {
          return fail_bool("duplicate " + std::string(key) + " line " + line_ref(ln) + " (first " +
                           line_ref(seen) + ")");
        }
        seen = ln;
        return true;
      };
      auto want_args = [&](std::size_t want) {
        if (nargs == want) return true;
        return fail_bool(std::string(key) + " " + line_ref(ln) + " has " + std::to_string(nargs) +
                         " values, expected " + std::to_string(want));
      };
      auto rest = [&]() { return std::vector<std::string_view>(tok.begin() + 1, tok.end()); };
      if (key == "VERSION") {
        if (!once(h.version_line) || !want_args(1)) return false;
        const std::string_view v = tok[1];
        if (v != "0.7" && v != ".7" && v != "0.6" && v != ".6" && v != "0.5" && v != ".5") {
          return fail_bool("unsupported VERSION " + quoted(v) + " " + line_ref(ln) +
                           " (expected 0.7, 0.6 or 0.5)");
        }
      } else if (key == "FIELDS" || key == "COLUMNS") {
        if (!once(h.fields_line)) return false;
        if (nargs == 0) return fail_bool("FIELDS " + line_ref(ln) + " names no field");
        h.names = rest();
      } else if (key == "SIZE") {
        if (!once(h.size_line)) return false;
        h.sizes = rest();
      } else if (key == "TYPE") {
        if (!once(h.type_line)) return false;
        h.types = rest();
      } else if (key == "COUNT") {
        if (!once(h.count_line)) return false;
        h.counts = rest();
      } else if (key == "WIDTH") {
        if (!once(h.width_line) || !want_args(1)) return false;
        if (!parse_unsigned(tok[1], h.width)) {
          return fail_bool("invalid WIDTH " + quoted(tok[1]) + " " + line_ref(ln) +
                           " (expected an integer from 0 to 4294967295)");
        }
      } else if (key == "HEIGHT") {
        if (!once(h.height_line) || !want_args(1)) return false;
        if (!parse_unsigned(tok[1], h.height)) {
          return fail_bool("invalid HEIGHT " + quoted(tok[1]) + " " + line_ref(ln) +
                           " (expected an integer from 0 to 4294967295)");
        }
      } else if (key == "POINTS") {
        if (!once(h.points_line) || !want_args(1)) return false;
        if (!parse_unsigned(tok[1], h.points)) {
          return fail_bool("invalid POINTS " + quoted(tok[1]) + " " + line_ref(ln) +
                           " (expected a non-negative integer)");
        }
      } else if (key == "VIEWPOINT") {
        if (!once(h.viewpoint_line) || !want_args(7)) return false;
        for (std::size_t i = 0; i < 7; ++i) {
          if (!parse_double(tok[i + 1], h.viewpoint[i])) {
            return fail_bool("invalid VIEWPOINT value " + quoted(tok[i + 1]) + " " + line_ref(ln));
          }
        }
      } else if (key == "DATA") {
        if (!want_args(1)) return false;
        const std::string_view kind = tok[1];
        if (kind == "ascii") {
          h.encoding = Encoding::ascii;
        } else if (kind == "binary") {
          h.encoding = Encoding::binary;
        } else if (kind == "binary_compressed") {
          h.encoding = Encoding::binary_compressed;
        } else {
          return fail_bool("unknown DATA kind " + quoted(kind) + " " + line_ref(ln) +
                           " (expected ascii, binary or binary_compressed)");
        }
        return true;
      } else {
        return fail_bool("unknown header keyword " + quoted(key) + " " + line_ref(ln));
      }
    }
    return fail_bool("missing DATA line: the header ends at line " + std::to_string(lines_.line()) +
                     " without one");
  }

  bool build_layout(const Header& h, Cloud& c) {
    if (h.fields_line == 0) return fail_bool("missing FIELDS line in the header");
    if (h.size_line == 0) return fail_bool("missing SIZE line in the header");
    if (h.type_line == 0) return fail_bool("missing TYPE line in the header");
    const std::size_t nf = h.names.size();
    auto mismatch = [&](const char* key, std::size_t got, std::size_t ln) {
      return fail_bool(std::string(key) + " " + line_ref(ln) + " has " + std::to_string(got) +
                       " values but FIELDS " + line_ref(h.fields_line) + " names " +
                       std::to_string(nf) + " fields");
    };
    if (h.sizes.size() != nf) return mismatch("SIZE", h.sizes.size(), h.size_line);
    if (h.types.size() != nf) return mismatch("TYPE", h.types.size(), h.type_line);
    if (h.count_line != 0 && h.counts.size() != nf) {
      return mismatch("COUNT", h.counts.size(), h.count_line);
    }
    const int dup = detail::first_duplicate(h.names);
    if (dup >= 0) {
      return fail_bool("duplicate field " + quoted(h.names[static_cast<std::size_t>(dup)]) +
                       " in FIELDS " + line_ref(h.fields_line));
    }
    c.fields.reserve(nf);
    for (std::size_t i = 0; i < nf; ++i) {
      Field f;
      if (!parse_field(h, i, f)) return false;
      c.fields.push_back(std::move(f));
    }
    // The point size is bounded: nf <= the file's size, bytes() <= 8 * 2^24.
    return set_dimensions(h, c);
  }

  // Field i of the header: its name, SIZE, TYPE and COUNT (1 without a COUNT line).
  bool parse_field(const Header& h, std::size_t i, Field& f) {
    f.name = std::string(h.names[i]);
    const std::string field = "field " + quoted(f.name);
    if (!detail::valid_field_name(f.name)) {
      return fail_bool("invalid " + field + " (control character) in FIELDS " + line_ref(h.fields_line));
    }
    std::uint8_t sz = 0;
    if (!parse_unsigned(h.sizes[i], sz) || (sz != 1 && sz != 2 && sz != 4 && sz != 8)) {
      return fail_bool("invalid SIZE " + quoted(h.sizes[i]) + " for " + field + " " + line_ref(h.size_line) +
                       " (expected 1, 2, 4 or 8)");
    }
    f.size = sz;
    const std::string_view t = h.types[i];
    if (t.size() != 1 || (t[0] != 'F' && t[0] != 'I' && t[0] != 'U')) {
      return fail_bool("unknown TYPE " + quoted(t) + " for " + field + " " + line_ref(h.type_line) +
                       " (expected F, I or U)");
    }
    f.type = t[0];
    if (!valid_field_type(f.type, f.size)) {
      return fail_bool("invalid size " + std::to_string(f.size) + " for TYPE " + std::string(1, f.type) + " of " +
                       field + " (SIZE " + line_ref(h.size_line) + ", TYPE " + line_ref(h.type_line) +
                       "; F takes 4 or 8)");
    }
    if (h.count_line != 0) {
      std::uint64_t count = 0;
      if (!parse_unsigned(h.counts[i], count) || count == 0 || count > static_cast<std::uint64_t>(max_field_count)) {
        return fail_bool("invalid COUNT " + quoted(h.counts[i]) + " for " + field + " " + line_ref(h.count_line) +
                         " (expected 1 to " + std::to_string(max_field_count) + ")");
      }
      f.count = static_cast<int>(count);
    }
    return true;
  }

  // WIDTH, HEIGHT and POINTS into the cloud's width x height: a v0.5/0.6 file without WIDTH is one
  // row of POINTS points; with both, they must agree.
  bool set_dimensions(const Header& h, Cloud& c) {
    if (h.width_line == 0 && h.points_line == 0) {
      return fail_bool("missing WIDTH and POINTS lines in the header");
    }
    if (h.width_line == 0 && h.height_line != 0) {
      return fail_bool("HEIGHT " + line_ref(h.height_line) + " without a WIDTH line");
    }
    const std::uint64_t points = h.points;
    if (h.width_line == 0) {
      if (points > std::numeric_limits<std::uint32_t>::max()) {
        return fail_bool("POINTS " + std::to_string(points) + " " + line_ref(h.points_line) +
                         " exceeds the largest WIDTH 4294967295");
      }
      c.width = static_cast<std::uint32_t>(points);
      c.height = 1;
    } else {
      c.width = h.width;
      c.height = h.height_line == 0 ? 1 : h.height;
      const std::uint64_t wh = static_cast<std::uint64_t>(c.width) * c.height;
      if (h.points_line != 0 && wh != points) {
        return fail_bool("WIDTH * HEIGHT = " + std::to_string(c.width) + " * " + std::to_string(c.height) + " = " +
                         std::to_string(wh) + " does not match POINTS " + std::to_string(points) + " " +
                         line_ref(h.points_line));
      }
    }
    if (c.height == 0 && c.width != 0) {
      return fail_bool("HEIGHT 0 " + line_ref(h.height_line) + " with WIDTH " + std::to_string(c.width));
    }
    c.viewpoint = h.viewpoint;
    return true;
  }

  bool read_ascii(Cloud& c) {
    const std::size_t n = c.size();
    const std::size_t ps = c.point_size();
    std::size_t values = 0;
    for (const Field& f : c.fields) values += static_cast<std::size_t>(f.count);
    // Each value takes at least two bytes (a digit and a separator): reserve no more than the
    // remaining bytes can hold, so that a lying POINTS line cannot make us allocate.
    const std::size_t fit = lines_.remaining() / (2 * values);
    c.data.reserve((n < fit ? n : fit) * ps);
    std::string_view line;
    std::vector<std::string_view> tok;
    std::size_t i = 0;
    while (i < n) {
      if (!lines_.next(line)) {
        return fail_bool("truncated ascii data: expected " + std::to_string(n) +
                         " points after the header, found " + std::to_string(i));
      }
      split(line, tok);
      if (tok.empty()) continue;
      const std::string where = line_ref(lines_.line()) + " (point " + std::to_string(i) + ")";
      if (tok.size() != values) {
        return fail_bool("expected " + std::to_string(values) + " values " + where + ", found " +
                         std::to_string(tok.size()));
      }
      const std::size_t base = c.data.size();
      c.data.resize(base + ps);
      std::uint8_t* rec = c.data.data() + base;
      std::size_t t = 0;
      for (const Field& f : c.fields) {
        for (int k = 0; k < f.count; ++k, ++t, rec += f.size) {
          const detail::ParseStatus s = detail::parse_value(tok[t], f.type, f.size, rec);
          if (s == detail::ParseStatus::ok) continue;
          std::string what = "field " + quoted(f.name);
          if (f.count > 1) what += "[" + std::to_string(k) + "]";
          what += " (" + detail::type_name(f.type, f.size) + ")";
          if (s == detail::ParseStatus::out_of_range) {
            return fail_bool(std::string(f.type == 'F' ? "number " : "integer ") + quoted(tok[t]) +
                             " out of range for " + what + " " + where);
          }
          return fail_bool("unparsable number " + quoted(tok[t]) + " for " + what + " " + where);
        }
      }
      ++i;
    }
    while (lines_.next(line)) {
      split(line, tok);
      if (!tok.empty()) {
        return fail_bool("unexpected data after the last point (" + std::to_string(n) +
                         " points) " + line_ref(lines_.line()));
      }
    }
    return true;
  }

  bool read_binary(Cloud& c, std::size_t total) {
    const std::size_t avail = lines_.remaining();
    if (avail < total) {
      return fail_bool("truncated binary data: expected " + std::to_string(total) +
                       " bytes after the header, found " + std::to_string(avail));
    }
    if (avail > total) {
      return fail_bool(std::to_string(avail - total) + " unexpected bytes after the binary data " +
                       "(expected " + std::to_string(total) + " bytes after the header, found " +
                       std::to_string(avail) + ")");
    }
    const std::uint8_t* p = bytes_ + lines_.pos();
    c.data.assign(p, p + total);
    return true;
  }

  bool read_compressed(Cloud& c, std::size_t total) {
    const std::size_t start = lines_.pos();
    const std::size_t avail = lines_.remaining();
    if (avail < 8) {
      return fail_bool("truncated binary_compressed data: expected an 8-byte size header at byte " +
                       std::to_string(start) + ", found " + std::to_string(avail) + " bytes");
    }
    const std::uint32_t comp = get_u32_le(bytes_ + start);
    const std::uint32_t uncomp = get_u32_le(bytes_ + start + 4);
    if (uncomp != total) {
      return fail_bool("binary_compressed uncompressed size " + std::to_string(uncomp) + " (byte " +
                       std::to_string(start + 4) +
                       ") does not match the header: " + std::to_string(c.size()) + " points of " +
                       std::to_string(c.point_size()) + " bytes = " + std::to_string(total));
    }
    if (comp > avail - 8) {
      return fail_bool("truncated binary_compressed data: compressed size " + std::to_string(comp) +
                       " (byte " + std::to_string(start) + ") exceeds the " +
                       std::to_string(avail - 8) + " bytes that follow");
    }
    // Bytes after the compressed block are ignored: PCL's writer pads its files with zeros.
    if (uncomp == 0) {
      if (comp != 0) {
        return fail_bool("bad LZF block: " + std::to_string(comp) +
                         " compressed bytes for an empty cloud");
      }
      return true;
    }
    if (static_cast<std::uint64_t>(uncomp) > lzf_max_expansion * comp) {
      return fail_bool("bad LZF block: " + std::to_string(comp) + " compressed bytes cannot hold " +
                       std::to_string(uncomp) + " uncompressed bytes (LZF expands at most " +
                       std::to_string(lzf_max_expansion) + " times)");
    }
    // Walk the stream before allocating: a header may claim any size its bytes cannot fill.
    const std::size_t decoded = lzf_decoded_size(bytes_ + start + 8, comp, uncomp);
    if (decoded != uncomp) {
      return fail_bool("bad LZF block at byte " + std::to_string(start + 8) + ": " +
                       (decoded == 0 ? std::string("corrupt compressed data (a code runs past the block, points "
                                                   "before its start, or overflows the stated size)")
                                     : "decompressed " + std::to_string(decoded) + " bytes, expected " +
                                           std::to_string(uncomp)));
    }
    std::vector<std::uint8_t> soa(uncomp);
    errno = 0;
    const unsigned got = lzf_decompress(bytes_ + start + 8, comp, soa.data(), uncomp);
    if (got != uncomp) {
      const int err = errno;
      std::string why = got == 0 ? std::string("corrupt compressed data") +
                                       (err == E2BIG    ? " (output overflows the stated size)"
                                        : err == EINVAL ? " (invalid back-reference)"
                                                        : "")
                                 : "decompressed " + std::to_string(got) + " bytes, expected " +
                                       std::to_string(uncomp);
      return fail_bool("bad LZF block at byte " + std::to_string(start + 8) + ": " + why);
    }
    // The payload holds each field's values for all points in turn; interleave into records.
    const std::size_t n = c.size();
    const std::size_t ps = c.point_size();
    c.data.resize(total);
    const std::uint8_t* src = soa.data();
    std::size_t offset = 0;
    for (const Field& f : c.fields) {
      const std::size_t fb = f.bytes();
      std::uint8_t* dst = c.data.data() + offset;
      for (std::size_t i = 0; i < n; ++i, src += fb, dst += ps) std::memcpy(dst, src, fb);
      offset += fb;
    }
    return true;
  }

  const std::uint8_t* bytes_;
  const std::string& name_;
  LineReader lines_;
  IoResult error_;
};

// Checks the writer's preconditions; empty string when the cloud can be written.
std::string check_writable(const Cloud& c) {
  if (c.fields.empty()) return "cloud has no fields";
  for (std::size_t i = 0; i < c.fields.size(); ++i) {
    const Field& f = c.fields[i];
    const std::string field = "field " + std::to_string(i) + " " + quoted(f.name);
    if (f.name.empty()) return "field " + std::to_string(i) + " has an empty name";
    if (!detail::valid_field_name(f.name)) {
      return field + " has white space or a control character";
    }
    if (!valid_field_type(f.type, f.size)) {
      return field + " has invalid type " + detail::type_name(f.type, f.size);
    }
    if (f.count < 1 || f.count > max_field_count) {
      return field + " has invalid count " + std::to_string(f.count);
    }
  }
  std::vector<std::string_view> names;
  names.reserve(c.fields.size());
  for (const Field& f : c.fields) names.push_back(f.name);
  const int dup = detail::first_duplicate(names);
  if (dup >= 0) {
    return "duplicate field " + std::to_string(dup) + " " +
           quoted(c.fields[static_cast<std::size_t>(dup)].name);
  }
  if (c.height == 0 && c.width != 0)
    return "cloud has height 0 and width " + std::to_string(c.width);
  const std::size_t ps = c.point_size();
  std::uint64_t total = 0;  // in 64 bits, as the reader counts (a 32-bit size_t wraps width * height)
  if (__builtin_mul_overflow(std::uint64_t{c.width} * std::uint64_t{c.height}, std::uint64_t{ps}, &total) ||
      std::uint64_t{c.data.size()} != total) {
    return "cloud data has " + std::to_string(c.data.size()) + " bytes, expected width * height " +
           "* point size = " + std::to_string(c.width) + " * " + std::to_string(c.height) + " * " +
           std::to_string(ps);
  }
  return {};
}

void append_header(std::string& out, const Cloud& c, Encoding enc) {
  out += "# .PCD v0.7 - Point Cloud Data file format\nVERSION 0.7\nFIELDS";
  for (const Field& f : c.fields) out += " " + f.name;
  out += "\nSIZE";
  for (const Field& f : c.fields) out += " " + std::to_string(f.size);
  out += "\nTYPE";
  for (const Field& f : c.fields) {
    out += ' ';
    out += f.type;
  }
  out += "\nCOUNT";
  for (const Field& f : c.fields) out += " " + std::to_string(f.count);
  out += "\nWIDTH " + std::to_string(c.width) + "\nHEIGHT " + std::to_string(c.height);
  out += "\nVIEWPOINT";
  for (const double v : c.viewpoint) {
    std::uint8_t le[8];
    std::uint64_t bits = 0;
    std::memcpy(&bits, &v, sizeof(bits));
    for (int i = 0; i < 8; ++i) le[i] = static_cast<std::uint8_t>(bits >> (8 * i));
    out += ' ';
    detail::append_value(out, le, 'F', 8);
  }
  out += "\nPOINTS " + std::to_string(c.size()) + "\nDATA " + to_string(enc) + "\n";
}

}  // namespace

const char* to_string(Encoding enc) noexcept {
  switch (enc) {
    case Encoding::ascii:
      return "ascii";
    case Encoding::binary:
      return "binary";
    case Encoding::binary_compressed:
      return "binary_compressed";
  }
  return "unknown";
}

IoResult read_pcd_buffer(const std::uint8_t* bytes,
                         std::size_t n,
                         const std::string& name,
                         Cloud& out) {
  static const std::uint8_t empty = 0;
  PcdReader reader(bytes == nullptr ? &empty : bytes, bytes == nullptr ? 0 : n, name);
  return reader.read(out);
}

IoResult read_pcd(const std::string& path, Cloud& out) {
  std::vector<std::uint8_t> bytes;
  IoResult r = detail::read_file(path, bytes);
  if (!r) return r;
  return read_pcd_buffer(bytes.data(), bytes.size(), path, out);
}

IoResult write_pcd_buffer(const Cloud& cloud,
                          Encoding enc,
                          std::string& out,
                          const std::string& name) {
  const std::string problem = check_writable(cloud);
  if (!problem.empty()) return {false, name + ": cannot write: " + problem};
  const std::size_t n = cloud.size();
  const std::size_t ps = cloud.point_size();
  std::string s;
  append_header(s, cloud, enc);
  switch (enc) {
    case Encoding::ascii: {
      const std::uint8_t* rec = cloud.data.data();
      for (std::size_t i = 0; i < n; ++i) {
        bool first = true;
        for (const Field& f : cloud.fields) {
          for (int k = 0; k < f.count; ++k, rec += f.size) {
            if (!first) s += ' ';
            first = false;
            detail::append_value(s, rec, f.type, f.size);
          }
        }
        s += '\n';
      }
      break;
    }
    case Encoding::binary:
      if (!cloud.data.empty()) {
        s.append(reinterpret_cast<const char*>(cloud.data.data()), cloud.data.size());
      }
      break;
    case Encoding::binary_compressed: {
      const std::size_t total = cloud.data.size();
      constexpr std::size_t lzf_limit = std::numeric_limits<std::uint32_t>::max();
      if (total > lzf_limit) {
        return {false, name + ": cannot write: " + std::to_string(total) +
                           " bytes of data exceed binary_compressed's 32-bit sizes"};
      }
      unsigned comp = 0;
      std::vector<std::uint8_t> packed;
      if (total != 0) {
        // Structure of arrays: each field's values for all points in turn.
        std::vector<std::uint8_t> soa(total);
        std::size_t offset = 0;
        std::uint8_t* dst = soa.data();
        for (const Field& f : cloud.fields) {
          const std::size_t fb = f.bytes();
          const std::uint8_t* src = cloud.data.data() + offset;
          for (std::size_t i = 0; i < n; ++i, src += ps, dst += fb) std::memcpy(dst, src, fb);
          offset += fb;
        }
        // Incompressible data grows by about one byte in 32 (a control byte per literal run).
        const std::size_t room = total + total / 16 + 64;
        packed.resize(room < lzf_limit ? room : lzf_limit);
        comp = lzf_compress(soa.data(), static_cast<unsigned>(total), packed.data(),
                            static_cast<unsigned>(packed.size()));
        if (comp == 0) return {false, name + ": cannot write: LZF compression failed"};
      }
      put_u32_le(s, comp);
      put_u32_le(s, static_cast<std::uint32_t>(total));
      if (comp != 0) s.append(reinterpret_cast<const char*>(packed.data()), comp);
      break;
    }
  }
  out = std::move(s);
  return {};
}

IoResult write_pcd(const std::string& path, const Cloud& cloud, Encoding enc) {
  std::string bytes;
  IoResult r = write_pcd_buffer(cloud, enc, bytes, path);
  if (!r) return r;
  std::FILE* f = std::fopen(path.c_str(), "wb");
  if (f == nullptr) {
    const int err = errno;
    return {false, path + ": cannot create file: " + std::strerror(err)};
  }
  const std::size_t put = std::fwrite(bytes.data(), 1, bytes.size(), f);
  const int err = errno;
  const bool closed = std::fclose(f) == 0;
  if (put != bytes.size() || !closed) {
    return {false, path + ": write error: " + std::strerror(put != bytes.size() ? err : errno)};
  }
  return {};
}

}  // namespace surfgrasp::io
