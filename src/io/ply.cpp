// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: 2026 surfgrasp contributors
//
// PLY reader. Like the PCD reader it parses the whole header, checks sizes against the bytes
// present before allocating, validates every element (also those it skips) and leaves the
// caller's cloud alone on failure.

#include "surfgrasp/io/ply.hpp"

#include <cstring>
#include <limits>
#include <string_view>
#include <utility>
#include <vector>
#include "text.hpp"

namespace surfgrasp::io {

namespace {

using detail::LineReader;
using detail::quoted;
using detail::split;

std::string line_ref(std::size_t line) { return "on line " + std::to_string(line); }

enum class Format { ascii, binary_le, binary_be };

struct PlyType {
  char type = 'F';
  int size = 4;
};

// PLY's type names, both the original and the sized spellings.
bool ply_type(std::string_view s, PlyType& t) {
  struct Entry {
    const char* name;
    PlyType type;
  };
  static constexpr Entry table[] = {
      {"char", {'I', 1}},  {"int8", {'I', 1}},    {"uchar", {'U', 1}},  {"uint8", {'U', 1}},
      {"short", {'I', 2}}, {"int16", {'I', 2}},   {"ushort", {'U', 2}}, {"uint16", {'U', 2}},
      {"int", {'I', 4}},   {"int32", {'I', 4}},   {"uint", {'U', 4}},   {"uint32", {'U', 4}},
      {"float", {'F', 4}}, {"float32", {'F', 4}}, {"double", {'F', 8}}, {"float64", {'F', 8}},
  };
  for (const Entry& e : table) {
    if (s == e.name) {
      t = e.type;
      return true;
    }
  }
  return false;
}

struct Property {
  std::string name;
  bool list = false;
  PlyType count_type;  // lists only
  PlyType type;        // scalar type, or a list's item type
};

struct Element {
  std::string name;
  std::uint64_t count = 0;
  std::vector<Property> props;
  std::size_t line = 0;

  bool fixed_size() const noexcept {
    for (const Property& p : props) {
      if (p.list) return false;
    }
    return true;
  }
  std::size_t scalar_bytes() const noexcept {
    std::size_t s = 0;
    for (const Property& p : props)
      s += static_cast<std::size_t>(p.list ? p.count_type.size : p.type.size);
    return s;
  }
};

// Little-endian host assumed nowhere: values are assembled byte by byte.
std::uint64_t load_uint(const std::uint8_t* p, int size, bool big_endian) noexcept {
  std::uint64_t v = 0;
  for (int i = 0; i < size; ++i) {
    const std::uint8_t b = big_endian ? p[i] : p[size - 1 - i];
    v = (v << 8) | b;
  }
  return v;
}

// Value of an integer list count as a signed 64-bit number.
std::int64_t load_count(const std::uint8_t* p, PlyType t, bool big_endian) noexcept {
  const std::uint64_t raw = load_uint(p, t.size, big_endian);
  if (t.type == 'U') return static_cast<std::int64_t>(raw);
  const int bits = 8 * t.size;
  const std::uint64_t sign = std::uint64_t{1} << (bits - 1);
  if ((raw & sign) == 0) return static_cast<std::int64_t>(raw);
  return static_cast<std::int64_t>(raw | ~((sign << 1) - 1));  // sign-extend (size < 8)
}

class PlyReader {
 public:
  PlyReader(const std::uint8_t* bytes, std::size_t n, const std::string& name)
      : bytes_(bytes), n_(n), name_(name), lines_(bytes, n) {}

  IoResult read(Cloud& out) {
    if (!parse_header()) return error_;
    if (!check_vertex()) return error_;
    Cloud c;
    c.width = static_cast<std::uint32_t>(elements_[vertex_].count);
    c.height = 1;
    for (const Property& p : elements_[vertex_].props) {
      c.fields.push_back({p.name, p.type.type, p.type.size, 1});
    }
    const bool ok = format_ == Format::ascii ? read_ascii(c) : read_binary(c);
    if (!ok) return error_;
    out = std::move(c);
    return {};
  }

 private:
  bool fail(std::string reason) {
    error_ = {false, name_ + ": " + reason};
    return false;
  }

  // The header: one keyword per line up to end_header (comments and obj_info skipped).
  bool parse_header() {
    std::string_view line;
    std::vector<std::string_view> tok;
    if (!lines_.next(line) || line != "ply") {
      return fail("not a PLY file: line 1 is " + quoted(line) + ", expected 'ply'");
    }
    while (lines_.next(line)) {
      const std::size_t ln = lines_.line();
      split(line, tok);
      if (tok.empty()) continue;
      const std::string_view key = tok[0];
      if (key == "comment" || key == "obj_info") continue;
      bool ok = true;
      if (key == "format") {
        ok = parse_format(tok, ln);
      } else if (key == "element") {
        ok = parse_element(tok, ln);
      } else if (key == "property") {
        ok = parse_property(tok, ln);
      } else if (key == "end_header") {
        if (tok.size() != 1) return fail("unexpected values after end_header " + line_ref(ln));
        if (format_line_ == 0) return fail("missing format line in the header");
        return check_duplicates();
      } else {
        return fail("unknown header keyword " + quoted(key) + " " + line_ref(ln));
      }
      if (!ok) return false;
    }
    return fail("missing end_header: the header ends at line " + std::to_string(lines_.line()) +
                " without one");
  }

  // format ascii|binary_little_endian|binary_big_endian 1.0, once.
  bool parse_format(const std::vector<std::string_view>& tok, std::size_t ln) {
    const std::size_t nargs = tok.size() - 1;
    if (format_line_ != 0) {
      return fail("duplicate format line " + line_ref(ln) + " (first " + line_ref(format_line_) + ")");
    }
    format_line_ = ln;
    if (nargs != 2) {
      return fail("format " + line_ref(ln) + " has " + std::to_string(nargs) +
                  " values, expected 2 (kind and version)");
    }
    if (tok[1] == "ascii") {
      format_ = Format::ascii;
    } else if (tok[1] == "binary_little_endian") {
      format_ = Format::binary_le;
    } else if (tok[1] == "binary_big_endian") {
      format_ = Format::binary_be;
    } else {
      return fail("unknown format " + quoted(tok[1]) + " " + line_ref(ln) +
                  " (expected ascii, binary_little_endian or binary_big_endian)");
    }
    if (tok[2] != "1.0") {
      return fail("unsupported format version " + quoted(tok[2]) + " " + line_ref(ln) + " (expected 1.0)");
    }
    return true;
  }

  // element NAME COUNT, after the format line; one vertex element at most.
  bool parse_element(const std::vector<std::string_view>& tok, std::size_t ln) {
    const std::size_t nargs = tok.size() - 1;
    if (format_line_ == 0) return fail("element " + line_ref(ln) + " before the format line");
    if (nargs != 2) {
      return fail("element " + line_ref(ln) + " has " + std::to_string(nargs) +
                  " values, expected 2 (name and count)");
    }
    Element e;
    e.name = std::string(tok[1]);
    e.line = ln;
    std::uint8_t buf[8];
    if (detail::parse_value(tok[2], 'U', 8, buf) != detail::ParseStatus::ok) {
      return fail("invalid count " + quoted(tok[2]) + " of element " + quoted(e.name) + " " + line_ref(ln) +
                  " (expected a non-negative integer)");
    }
    e.count = load_uint(buf, 8, false);
    if (e.name == "vertex") {
      // Other names may repeat harmlessly; two vertex lists would be ambiguous.
      if (vertex_ != npos) {
        return fail("duplicate element 'vertex' " + line_ref(ln) + " (first " + line_ref(elements_[vertex_].line) +
                    ")");
      }
      vertex_ = elements_.size();
    }
    elements_.push_back(std::move(e));
    return true;
  }

  // property TYPE NAME, or property list COUNT_TYPE ITEM_TYPE NAME, of the last element.
  bool parse_property(const std::vector<std::string_view>& tok, std::size_t ln) {
    const std::size_t nargs = tok.size() - 1;
    if (elements_.empty()) return fail("property " + line_ref(ln) + " before any element");
    Property p;
    if (nargs >= 1 && tok[1] == "list") {
      if (nargs != 4) {
        return fail("list property " + line_ref(ln) + " has " + std::to_string(nargs - 1) +
                    " values, expected 3 (count type, item type, name)");
      }
      p.list = true;
      if (!ply_type(tok[2], p.count_type) || p.count_type.type == 'F') {
        return fail("invalid list count type " + quoted(tok[2]) + " " + line_ref(ln) +
                    " (expected an integer type such as uchar or int)");
      }
      if (!ply_type(tok[3], p.type)) return fail("unknown property type " + quoted(tok[3]) + " " + line_ref(ln));
      p.name = std::string(tok[4]);
    } else {
      if (nargs != 2) {
        return fail("property " + line_ref(ln) + " has " + std::to_string(nargs) +
                    " values, expected 2 (type and name)");
      }
      if (!ply_type(tok[1], p.type)) return fail("unknown property type " + quoted(tok[1]) + " " + line_ref(ln));
      p.name = std::string(tok[2]);
    }
    if (!detail::valid_field_name(p.name)) {
      return fail("invalid property name " + quoted(p.name) + " (control character) " + line_ref(ln));
    }
    elements_.back().props.push_back(std::move(p));
    return true;
  }

  bool check_duplicates() {
    std::vector<std::string_view> names;
    for (const Element& e : elements_) {
      names.clear();
      for (const Property& p : e.props) names.push_back(p.name);
      const int dup = detail::first_duplicate(names);
      if (dup >= 0) {
        return fail("duplicate property " + quoted(names[static_cast<std::size_t>(dup)]) +
                    " in element " + quoted(e.name) + " (element " + line_ref(e.line) + ")");
      }
    }
    return true;
  }

  bool check_vertex() {
    if (vertex_ == npos) return fail("missing element vertex in the header");
    const Element& v = elements_[vertex_];
    for (const Property& p : v.props) {
      if (p.list) {
        return fail("list property " + quoted(p.name) +
                    " in element vertex is not supported (element " + line_ref(v.line) + ")");
      }
    }
    for (const char* axis : {"x", "y", "z"}) {
      bool found = false;
      for (const Property& p : v.props) found = found || p.name == axis;
      if (!found) {
        return fail(std::string("element vertex (") + line_ref(v.line) + ") has no property '" +
                    axis + "'");
      }
    }
    if (v.count > std::numeric_limits<std::uint32_t>::max()) {
      return fail("vertex count " + std::to_string(v.count) + " " + line_ref(v.line) +
                  " exceeds 4294967295");
    }
    return true;
  }

  std::string instance(const Element& e, std::uint64_t i) const {
    return "element " + quoted(e.name) + " #" + std::to_string(i);
  }

  // ---- binary ----

  bool read_binary(Cloud& c) {
    const bool be = format_ == Format::binary_be;
    std::size_t pos = lines_.pos();
    for (const Element& e : elements_) {
      if (e.props.empty()) continue;  // takes no bytes, whatever its count
      const std::size_t avail = n_ - pos;
      if (e.fixed_size()) {
        const std::size_t rec = e.scalar_bytes();
        std::uint64_t need = 0;
        if (__builtin_mul_overflow(e.count, std::uint64_t{rec}, &need) || need > avail) {
          return fail("truncated binary data: element " + quoted(e.name) + " needs " +
                      std::to_string(e.count) + " * " + std::to_string(rec) +
                      " bytes at byte offset " + std::to_string(pos) + ", found " +
                      std::to_string(avail));
        }
        if (&e == &elements_[vertex_]) {
          const std::uint8_t* src = bytes_ + pos;
          c.data.assign(src, src + need);
          if (be) swap_records(c);
        }
        pos += static_cast<std::size_t>(need);
        continue;
      }
      for (std::uint64_t i = 0; i < e.count; ++i) {
        for (const Property& p : e.props) {
          if (!p.list) {
            if (n_ - pos < static_cast<std::size_t>(p.type.size)) return truncated(e, i, pos);
            pos += static_cast<std::size_t>(p.type.size);
            continue;
          }
          if (n_ - pos < static_cast<std::size_t>(p.count_type.size)) return truncated(e, i, pos);
          const std::int64_t k = load_count(bytes_ + pos, p.count_type, be);
          if (k < 0) {
            return fail("negative list count " + std::to_string(k) + " in property " +
                        quoted(p.name) + " of " + instance(e, i) + " at byte offset " +
                        std::to_string(pos));
          }
          pos += static_cast<std::size_t>(p.count_type.size);
          std::uint64_t items = 0;
          if (__builtin_mul_overflow(static_cast<std::uint64_t>(k),
                                     static_cast<std::uint64_t>(p.type.size), &items) ||
              items > n_ - pos) {
            return truncated(e, i, pos);
          }
          pos += static_cast<std::size_t>(items);
        }
      }
    }
    if (pos != n_) {
      return fail(std::to_string(n_ - pos) + " unexpected bytes after the last element, at " +
                  "byte offset " + std::to_string(pos));
    }
    return true;
  }

  bool truncated(const Element& e, std::uint64_t i, std::size_t pos) {
    return fail("truncated binary data in " + instance(e, i) + " at byte offset " +
                std::to_string(pos) + " (file size " + std::to_string(n_) + ")");
  }

  // Big-endian records to little-endian, property by property.
  static void swap_records(Cloud& c) {
    const std::size_t ps = c.point_size();
    for (std::size_t off = 0; off + ps <= c.data.size(); off += ps) {
      std::uint8_t* p = c.data.data() + off;
      for (const Field& f : c.fields) {
        for (int a = 0, b = f.size - 1; a < b; ++a, --b) std::swap(p[a], p[b]);
        p += f.size;
      }
    }
  }

  // ---- ascii ----

  bool read_ascii(Cloud& c) {
    std::string_view line;
    std::vector<std::string_view> tok;
    for (std::size_t ei = 0; ei < elements_.size(); ++ei) {
      const Element& e = elements_[ei];
      if (e.props.empty()) continue;  // no values, so no lines
      const bool is_vertex = ei == vertex_;
      const std::size_t ps = c.point_size();
      if (is_vertex) {
        // Each value takes at least two bytes: never reserve more than the rest could hold.
        const std::size_t fit = lines_.remaining() / (2 * e.props.size());
        const std::size_t n = static_cast<std::size_t>(e.count);
        c.data.reserve((n < fit ? n : fit) * ps);
      }
      for (std::uint64_t i = 0; i < e.count; ++i) {
        do {
          if (!lines_.next(line)) {
            return fail("truncated ascii data: element " + quoted(e.name) + " expects " +
                        std::to_string(e.count) + " lines, found " + std::to_string(i));
          }
          split(line, tok);
        } while (tok.empty());
        const std::string where = line_ref(lines_.line()) + " (" + instance(e, i) + ")";
        std::uint8_t scratch[8];
        std::uint8_t* rec = nullptr;
        if (is_vertex) {
          const std::size_t base = c.data.size();
          c.data.resize(base + ps);
          rec = c.data.data() + base;
        }
        std::size_t t = 0;
        for (const Property& p : e.props) {
          if (!p.list) {
            if (t >= tok.size()) return wrong_count(tok.size(), where);
            std::uint8_t* dst = rec != nullptr ? rec : scratch;
            if (!parse(tok[t++], p.type, p.name, where, dst)) return false;
            if (rec != nullptr) rec += p.type.size;
            continue;
          }
          if (t >= tok.size()) return wrong_count(tok.size(), where);
          if (!parse(tok[t], p.count_type, p.name + " count", where, scratch)) return false;
          const std::int64_t k = load_count(scratch, p.count_type, false);
          if (k < 0) {
            return fail("negative list count " + std::to_string(k) + " in property " +
                        quoted(p.name) + " " + where);
          }
          ++t;
          if (static_cast<std::uint64_t>(k) > tok.size() - t) {
            return fail("list " + quoted(p.name) + " " + where + " announces " + std::to_string(k) +
                        " items, but the line has " + std::to_string(tok.size() - t) +
                        " values left");
          }
          for (std::int64_t j = 0; j < k; ++j) {
            if (!parse(tok[t++], p.type, p.name, where, scratch)) return false;
          }
        }
        if (t != tok.size()) return wrong_count(tok.size(), where, t);
      }
    }
    while (lines_.next(line)) {
      split(line, tok);
      if (!tok.empty()) {
        return fail("unexpected data after the last element " + line_ref(lines_.line()));
      }
    }
    return true;
  }

  bool wrong_count(std::size_t found, const std::string& where, std::size_t expected = 0) {
    if (expected == 0)
      return fail("too few values " + where + " (found " + std::to_string(found) + ")");
    return fail("expected " + std::to_string(expected) + " values " + where + ", found " +
                std::to_string(found));
  }

  bool parse(std::string_view token,
             PlyType t,
             const std::string& prop,
             const std::string& where,
             std::uint8_t* out) {
    const detail::ParseStatus s = detail::parse_value(token, t.type, t.size, out);
    if (s == detail::ParseStatus::ok) return true;
    const std::string what =
        "property " + quoted(prop) + " (" + detail::type_name(t.type, t.size) + ")";
    if (s == detail::ParseStatus::out_of_range) {
      return fail(std::string(t.type == 'F' ? "number " : "integer ") + quoted(token) +
                  " out of range for " + what + " " + where);
    }
    return fail("unparsable number " + quoted(token) + " for " + what + " " + where);
  }

  static constexpr std::size_t npos = static_cast<std::size_t>(-1);

  const std::uint8_t* bytes_;
  std::size_t n_;
  const std::string& name_;
  LineReader lines_;
  Format format_ = Format::ascii;
  std::size_t format_line_ = 0;  // the header line of the format statement (0: none yet)
  std::vector<Element> elements_;
  std::size_t vertex_ = npos;
  IoResult error_;
};

}  // namespace

IoResult read_ply_buffer(const std::uint8_t* bytes,
                         std::size_t n,
                         const std::string& name,
                         Cloud& out) {
  static const std::uint8_t empty = 0;
  PlyReader reader(bytes == nullptr ? &empty : bytes, bytes == nullptr ? 0 : n, name);
  return reader.read(out);
}

IoResult read_ply(const std::string& path, Cloud& out) {
  std::vector<std::uint8_t> bytes;
  IoResult r = detail::read_file(path, bytes);
  if (!r) return r;
  return read_ply_buffer(bytes.data(), bytes.size(), path, out);
}

}  // namespace surfgrasp::io
