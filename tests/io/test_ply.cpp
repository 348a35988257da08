// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: 2026 surfgrasp contributors
//
// PLY reader: the same vertices written as ascii, binary little-endian and binary big-endian
// (generated here) read back equal; other elements are skipped wherever they are; one test per
// rejection path.

#include "support/catch.hpp"
#include <cmath>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <limits>
#include <string>
#include <vector>

#include "surfgrasp/io/cloud.hpp"
#include "surfgrasp/io/pcd.hpp"
#include "surfgrasp/io/ply.hpp"

using namespace surfgrasp;
using namespace surfgrasp::io;

namespace {

enum class Fmt { ascii, le, be };

const char* format_line(Fmt f) {
  switch (f) {
    case Fmt::ascii:
      return "format ascii 1.0\n";
    case Fmt::le:
      return "format binary_little_endian 1.0\n";
    default:
      return "format binary_big_endian 1.0\n";
  }
}

// Appends one value in the file's encoding (test host is little-endian).
template <class T>
void put(std::string& s, Fmt f, T v) {
  if (f == Fmt::ascii) {
    if (!s.empty() && s.back() != '\n') s += ' ';
    if constexpr (std::is_floating_point_v<T>) {
      char buf[64];
      std::snprintf(buf, sizeof(buf), "%.17g", static_cast<double>(v));
      s += buf;
    } else {
      s += std::to_string(static_cast<long long>(v));
    }
    return;
  }
  unsigned char b[sizeof(T)];
  std::memcpy(b, &v, sizeof(T));
  if (f == Fmt::be) {
    for (std::size_t i = 0; i < sizeof(T) / 2; ++i) std::swap(b[i], b[sizeof(T) - 1 - i]);
  }
  s.append(reinterpret_cast<const char*>(b), sizeof(T));
}

void end_element(std::string& s, Fmt f) {
  if (f == Fmt::ascii) s += '\n';
}

IoResult read_text(const std::string& text, Cloud& out, const std::string& name = "bad.ply") {
  return read_ply_buffer(reinterpret_cast<const std::uint8_t*>(text.data()), text.size(), name,
                         out);
}

Cloud sentinel() {
  Cloud c;
  c.fields = {{"sentinel", 'U', 1, 1}};
  c.width = 1;
  c.data = {42};
  return c;
}

void expect_rejected(const std::string& text, const std::string& reason) {
  Cloud out = sentinel();
  const IoResult r = read_text(text, out);
  INFO("message: " << r.message);
  REQUIRE_FALSE(r.ok);
  CHECK(r.message.rfind("bad.ply: ", 0) == 0);
  CHECK(r.message.find(reason) != std::string::npos);
  CHECK(out == sentinel());
}

struct Vertex {
  float x, y, z;
  std::uint8_t red, green, blue;
  double quality;
};

const Vertex vertices[] = {
    {0.5f, -1.25f, 2.0f, 255, 0, 10, 0.1},
    {1e-3f, 3.4028235e38f, -0.0f, 1, 2, 3, -1e300},
    {-7.0f, 0.0f, 1.0f / 3.0f, 128, 64, 32, 1.0 / 3.0},
};

// A mesh with a face element before or after the vertices.
std::string mesh(Fmt f, bool faces_first) {
  std::string s = "ply\n";
  s += format_line(f);
  s += "comment made by the surfgrasp tests\nobj_info nothing to see\n";
  auto face_header = [&] {
    s += "element face 2\nproperty list uchar int vertex_indices\nproperty uchar flags\n";
  };
  auto vertex_header = [&] {
    s += "element vertex 3\nproperty float x\nproperty float y\nproperty float z\n"
         "property uchar red\nproperty uchar green\nproperty uchar blue\n"
         "property double quality\n";
  };
  if (faces_first) face_header();
  vertex_header();
  if (!faces_first) face_header();
  s += "element edge 1\nproperty int vertex1\nproperty int vertex2\n";
  s += "element empty 5\n";  // no properties: takes no bytes and no lines
  s += "end_header\n";
  auto faces = [&] {
    put<std::uint8_t>(s, f, 3);
    put<std::int32_t>(s, f, 0);
    put<std::int32_t>(s, f, 1);
    put<std::int32_t>(s, f, 2);
    put<std::uint8_t>(s, f, 7);
    end_element(s, f);
    put<std::uint8_t>(s, f, 0);  // an empty list
    put<std::uint8_t>(s, f, 9);
    end_element(s, f);
  };
  auto verts = [&] {
    for (const Vertex& v : vertices) {
      put(s, f, v.x);
      put(s, f, v.y);
      put(s, f, v.z);
      put(s, f, v.red);
      put(s, f, v.green);
      put(s, f, v.blue);
      put(s, f, v.quality);
      end_element(s, f);
    }
  };
  if (faces_first) faces();
  verts();
  if (!faces_first) faces();
  put<std::int32_t>(s, f, 0);
  put<std::int32_t>(s, f, 2);
  end_element(s, f);
  return s;
}

}  // namespace

TEST_CASE("ply: ascii, little- and big-endian meshes read to the same cloud", "[io][ply]") {
  Cloud reference;
  bool have_reference = false;
  for (const bool faces_first : {false, true}) {
    for (const Fmt f : {Fmt::ascii, Fmt::le, Fmt::be}) {
      INFO("format " << static_cast<int>(f) << " faces first " << faces_first);
      Cloud c;
      const IoResult r = read_text(mesh(f, faces_first), c, "mesh.ply");
      INFO(r.message);
      REQUIRE(r.ok);
      REQUIRE(c.fields.size() == 7);
      CHECK(c.fields[0] == Field{"x", 'F', 4, 1});
      CHECK(c.fields[3] == Field{"red", 'U', 1, 1});
      CHECK(c.fields[6] == Field{"quality", 'F', 8, 1});
      CHECK(c.width == 3);
      CHECK(c.height == 1);
      CHECK(c.point_size() == 3 * 4 + 3 + 8);
      const Matrix3X<float> p = c.xyz<float>();
      for (int i = 0; i < 3; ++i) {
        CHECK(p(0, i) == vertices[i].x);
        CHECK(p(1, i) == vertices[i].y);
        CHECK(p(2, i) == vertices[i].z);
        CHECK(c.values("green")[i] == vertices[i].green);
        CHECK(c.values("quality")[i] == vertices[i].quality);
      }
      CHECK(std::signbit(p(2, 1)));
      if (!have_reference) {
        reference = c;
        have_reference = true;
      }
      CHECK(c == reference);
    }
  }
}

TEST_CASE("ply: big-endian double coordinates", "[io][ply]") {
  std::string s =
      "ply\nformat binary_big_endian 1.0\nelement vertex 2\nproperty float64 x\n"
      "property float64 y\nproperty float64 z\nend_header\n";
  const double values[] = {0.1, -2.0e-300, 12345.678901234567, 1.0 / 7.0, -0.0, 6.02214076e23};
  for (const double v : values) put(s, Fmt::be, v);
  Cloud c;
  const IoResult r = read_text(s, c, "be.ply");
  INFO(r.message);
  REQUIRE(r.ok);
  CHECK(c.fields[0] == Field{"x", 'F', 8, 1});
  const Matrix3X<double> m = c.xyz<double>();
  for (int i = 0; i < 6; ++i) CHECK(m(i % 3, i / 3) == values[i]);
  // Stored little-endian: the first byte of x is the low byte of 0.1's bits.
  std::uint64_t bits = 0;
  std::memcpy(&bits, &values[0], 8);
  CHECK(c.data[0] == static_cast<std::uint8_t>(bits & 0xff));
}

TEST_CASE("ply: every property type maps to its PCD field type", "[io][ply]") {
  const char* names[] = {"char",   "int8",    "uchar",  "uint8",  "short", "int16",
                         "ushort", "uint16",  "int",    "int32",  "uint",  "uint32",
                         "float",  "float32", "double", "float64"};
  const Field expected[] = {
      {"p0", 'I', 1, 1},  {"p1", 'I', 1, 1},  {"p2", 'U', 1, 1},  {"p3", 'U', 1, 1},
      {"p4", 'I', 2, 1},  {"p5", 'I', 2, 1},  {"p6", 'U', 2, 1},  {"p7", 'U', 2, 1},
      {"p8", 'I', 4, 1},  {"p9", 'I', 4, 1},  {"p10", 'U', 4, 1}, {"p11", 'U', 4, 1},
      {"p12", 'F', 4, 1}, {"p13", 'F', 4, 1}, {"p14", 'F', 8, 1}, {"p15", 'F', 8, 1}};
  for (const Fmt f : {Fmt::ascii, Fmt::le, Fmt::be}) {
    std::string s = std::string("ply\n") + format_line(f) + "element vertex 1\n";
    for (int i = 0; i < 16; ++i) {
      s += std::string("property ") + names[i] + " p" + std::to_string(i) + "\n";
    }
    s += "property float x\nproperty float y\nproperty float z\nend_header\n";
    put<std::int8_t>(s, f, -128);
    put<std::int8_t>(s, f, 127);
    put<std::uint8_t>(s, f, 255);
    put<std::uint8_t>(s, f, 0);
    put<std::int16_t>(s, f, -32768);
    put<std::int16_t>(s, f, 32767);
    put<std::uint16_t>(s, f, 65535);
    put<std::uint16_t>(s, f, 1);
    put<std::int32_t>(s, f, std::numeric_limits<std::int32_t>::min());
    put<std::int32_t>(s, f, std::numeric_limits<std::int32_t>::max());
    put<std::uint32_t>(s, f, 4294967295u);
    put<std::uint32_t>(s, f, 2);
    put<float>(s, f, 0.25f);
    put<float>(s, f, -8.0f);
    put<double>(s, f, 0.125);
    put<double>(s, f, 1e-300);
    put<float>(s, f, 1.0f);
    put<float>(s, f, 2.0f);
    put<float>(s, f, 3.0f);
    end_element(s, f);
    Cloud c;
    const IoResult r = read_text(s, c, "types.ply");
    INFO(r.message);
    REQUIRE(r.ok);
    REQUIRE(c.fields.size() == 19);
    for (int i = 0; i < 16; ++i) CHECK(c.fields[i] == expected[i]);
    CHECK(c.values("p0")[0] == -128.0);
    CHECK(c.values("p2")[0] == 255.0);
    CHECK(c.values("p4")[0] == -32768.0);
    CHECK(c.values("p6")[0] == 65535.0);
    CHECK(c.values("p8")[0] == static_cast<double>(std::numeric_limits<std::int32_t>::min()));
    CHECK(c.values("p10")[0] == 4294967295.0);
    CHECK(c.values("p13")[0] == -8.0);
    CHECK(c.values("p15")[0] == 1e-300);
    CHECK(c.xyz<double>()(2, 0) == 3.0);
  }
}

TEST_CASE("ply: a PLY cloud can be saved as PCD and read back equal", "[io][ply]") {
  Cloud c;
  REQUIRE(read_text(mesh(Fmt::be, true), c, "mesh.ply").ok);
  for (const Encoding enc : {Encoding::ascii, Encoding::binary, Encoding::binary_compressed}) {
    std::string bytes;
    REQUIRE(write_pcd_buffer(c, enc, bytes).ok);
    Cloud back;
    REQUIRE(read_pcd_buffer(reinterpret_cast<const std::uint8_t*>(bytes.data()), bytes.size(),
                            "mesh.pcd", back)
                .ok);
    CHECK(back == c);
  }
}

TEST_CASE("ply: read_ply and read_cloud read files", "[io][ply]") {
  const auto dir = std::filesystem::temp_directory_path();
  const std::string path = (dir / "surfgrasp_test_io_mesh.Ply").string();
  const std::string plain = (dir / "surfgrasp_test_io_mesh_noext").string();
  const std::string text = mesh(Fmt::le, false);
  for (const std::string& p : {path, plain}) {
    std::FILE* f = std::fopen(p.c_str(), "wb");
    REQUIRE(f != nullptr);
    REQUIRE(std::fwrite(text.data(), 1, text.size(), f) == text.size());
    std::fclose(f);
  }
  Cloud a, b, c;
  REQUIRE(read_ply(path, a).ok);
  REQUIRE(read_cloud(path, b).ok);
  const IoResult r = read_cloud(plain, c);  // sniffs "ply\n"
  INFO(r.message);
  REQUIRE(r.ok);
  CHECK(a.width == 3);
  CHECK(a == b);
  CHECK(a == c);
  std::filesystem::remove(path);
  std::filesystem::remove(plain);
  Cloud out = sentinel();
  const IoResult missing = read_ply("/nonexistent/mesh.ply", out);
  REQUIRE_FALSE(missing.ok);
  CHECK(missing.message.rfind("/nonexistent/mesh.ply: cannot open file", 0) == 0);
  CHECK(out == sentinel());
}

TEST_CASE("ply: ascii accepts CRLF line ends and blank lines", "[io][ply]") {
  const std::string s =
      "ply\r\nformat ascii 1.0\r\nelement vertex 2\r\nproperty float x\r\nproperty float y\r\n"
      "property float z\r\nend_header\r\n1 2 3\r\n\r\n4 5 nan\r\n";
  Cloud c;
  const IoResult r = read_text(s, c, "crlf.ply");
  INFO(r.message);
  REQUIRE(r.ok);
  CHECK(c.width == 2);
  CHECK(std::isnan(c.xyz<float>()(2, 1)));
}

// ------------------------------------------------------------------------------------------------
// Rejections

namespace {

std::string xyz_head(Fmt f, const std::string& count = "1") {
  return std::string("ply\n") + format_line(f) + "element vertex " + count +
         "\nproperty float x\nproperty float y\nproperty float z\n";
}

}  // namespace

TEST_CASE("ply: header errors", "[io][ply][errors]") {
  SECTION("not a PLY file") { expect_rejected("plx\n", "not a PLY file: line 1 is 'plx'"); }
  SECTION("empty") { expect_rejected("", "not a PLY file"); }
  SECTION("missing format") { expect_rejected("ply\nend_header\n", "missing format line"); }
  SECTION("element before format") {
    expect_rejected("ply\nelement vertex 1\n", "element on line 2 before the format line");
  }
  SECTION("unknown format") {
    expect_rejected("ply\nformat binary 1.0\n", "unknown format 'binary' on line 2");
  }
  SECTION("unsupported version") {
    expect_rejected("ply\nformat ascii 2.0\n", "unsupported format version '2.0' on line 2");
  }
  SECTION("duplicate format") {
    expect_rejected("ply\nformat ascii 1.0\nformat ascii 1.0\n", "duplicate format line");
  }
  SECTION("unknown keyword") {
    expect_rejected("ply\nformat ascii 1.0\nfoo bar\n", "unknown header keyword 'foo' on line 3");
  }
  SECTION("property before element") {
    expect_rejected("ply\nformat ascii 1.0\nproperty float x\n",
                    "property on line 3 before any element");
  }
  SECTION("unknown property type") {
    expect_rejected("ply\nformat ascii 1.0\nelement vertex 1\nproperty half x\n",
                    "unknown property type 'half' on line 4");
  }
  SECTION("float list count type") {
    expect_rejected("ply\nformat ascii 1.0\nelement face 1\nproperty list float int idx\n",
                    "invalid list count type 'float' on line 4");
  }
  SECTION("malformed list property") {
    expect_rejected("ply\nformat ascii 1.0\nelement face 1\nproperty list uchar int\n",
                    "list property on line 4 has 2 values, expected 3");
  }
  SECTION("bad element count") {
    expect_rejected("ply\nformat ascii 1.0\nelement vertex -3\n",
                    "invalid count '-3' of element 'vertex' on line 3");
  }
  SECTION("duplicate element") {
    expect_rejected(xyz_head(Fmt::ascii) + "element vertex 1\n",
                    "duplicate element 'vertex' on line 7 (first on line 3)");
  }
  SECTION("duplicate property") {
    expect_rejected(xyz_head(Fmt::ascii) + "property float x\nend_header\n",
                    "duplicate property 'x' in element 'vertex' (element on line 3)");
  }
  SECTION("missing end_header") {
    expect_rejected(xyz_head(Fmt::ascii), "missing end_header: the header ends at line 6");
  }
  SECTION("missing vertex") {
    expect_rejected("ply\nformat ascii 1.0\nelement face 0\nend_header\n",
                    "missing element vertex");
  }
  SECTION("missing z") {
    expect_rejected(
        "ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\n"
        "property float y\nend_header\n1 2\n",
        "element vertex (on line 3) has no property 'z'");
  }
  SECTION("list in vertex") {
    expect_rejected(xyz_head(Fmt::ascii) + "property list uchar int n\nend_header\n",
                    "list property 'n' in element vertex is not supported");
  }
  SECTION("vertex count too large") {
    expect_rejected(xyz_head(Fmt::le, "4294967296") + "end_header\n",
                    "vertex count 4294967296 on line 3 exceeds 4294967295");
  }
}

TEST_CASE("ply: binary data errors", "[io][ply][errors]") {
  SECTION("truncated vertices") {
    expect_rejected(xyz_head(Fmt::le, "2") + "end_header\n" + std::string(20, '\0'),
                    "truncated binary data: element 'vertex' needs 2 * 12 bytes at byte offset");
  }
  SECTION("lying vertex count") {
    expect_rejected(xyz_head(Fmt::be, "4000000000") + "end_header\n" + std::string(12, '\0'),
                    "truncated binary data: element 'vertex' needs 4000000000 * 12 bytes");
  }
  SECTION("truncated list") {
    std::string s =
        xyz_head(Fmt::le) + "element face 1\nproperty list uchar int vertex_indices\nend_header\n";
    s += std::string(12, '\0');
    s += '\x03';
    s += std::string(8, '\0');  // two of the three indices
    expect_rejected(s, "truncated binary data in element 'face' #0 at byte offset");
  }
  SECTION("huge face count") {
    std::string s = xyz_head(Fmt::le) +
                    "element face 99999999999999\nproperty list uchar int vertex_indices\n"
                    "end_header\n";
    s += std::string(12, '\0');
    s += std::string(3, '\0');  // three empty faces, then the data ends
    expect_rejected(s, "truncated binary data in element 'face' #3");
  }
  SECTION("negative list count") {
    std::string s =
        xyz_head(Fmt::be) + "element face 1\nproperty list char int vertex_indices\nend_header\n";
    s += std::string(12, '\0');
    s += '\xff';
    expect_rejected(s,
                    "negative list count -1 in property 'vertex_indices' of element 'face' "
                    "#0 at byte offset");
  }
  SECTION("trailing bytes") {
    expect_rejected(xyz_head(Fmt::le) + "end_header\n" + std::string(14, '\0'),
                    "2 unexpected bytes after the last element");
  }
}

TEST_CASE("ply: ascii data errors", "[io][ply][errors]") {
  const std::string head = xyz_head(Fmt::ascii, "2") + "end_header\n";
  SECTION("truncated") {
    expect_rejected(head + "1 2 3\n",
                    "truncated ascii data: element 'vertex' expects 2 lines, found 1");
  }
  SECTION("too few values") {
    expect_rejected(head + "1 2 3\n4 5\n",
                    "too few values on line 9 (element 'vertex' #1) (found 2)");
  }
  SECTION("extra values") {
    expect_rejected(head + "1 2 3 4\n4 5 6\n",
                    "expected 3 values on line 8 (element 'vertex' #0), found 4");
  }
  SECTION("unparsable") {
    expect_rejected(head + "1 2 3\n4 five 6\n",
                    "unparsable number 'five' for property 'y' (F 4) on line 9 "
                    "(element 'vertex' #1)");
  }
  SECTION("integer out of range") {
    expect_rejected(
        "ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\n"
        "property float y\nproperty float z\nproperty uchar red\nend_header\n"
        "1 2 3 300\n",
        "integer '300' out of range for property 'red' (U 1)");
  }
  SECTION("data after the last element") {
    expect_rejected(head + "1 2 3\n4 5 6\n7 8 9\n",
                    "unexpected data after the last element on line 10");
  }
  SECTION("bad values in a skipped element") {
    const std::string s = xyz_head(Fmt::ascii) +
                          "element face 1\nproperty list uchar int vertex_indices\nend_header\n"
                          "1 2 3\n3 0 1 x\n";
    expect_rejected(s,
                    "unparsable number 'x' for property 'vertex_indices' (I 4) on line 11 "
                    "(element 'face' #0)");
  }
  SECTION("list count beyond the line") {
    const std::string s = xyz_head(Fmt::ascii) +
                          "element face 1\nproperty list uchar int vertex_indices\nend_header\n"
                          "1 2 3\n4 0 1 2\n";
    expect_rejected(s,
                    "list 'vertex_indices' on line 11 (element 'face' #0) announces 4 items, "
                    "but the line has 3 values left");
  }
  SECTION("negative ascii list count") {
    const std::string s = xyz_head(Fmt::ascii) +
                          "element face 1\nproperty list char int vertex_indices\nend_header\n"
                          "1 2 3\n-2 0 1\n";
    expect_rejected(s, "negative list count -2 in property 'vertex_indices' on line 11");
  }
}
