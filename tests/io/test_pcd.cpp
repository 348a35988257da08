// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: 2026 surfgrasp contributors
//
// PCD reader and writer: exact round trips in every encoding, the shared real clouds, and one
// test per rejection path (the message must name the file and the reason, and the output cloud
// must stay untouched).

#include "support/catch.hpp"
#include "support/shared_data.hpp"
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <limits>
#include <random>
#include <string>
#include <vector>

#include "surfgrasp/io/cloud.hpp"
#include "surfgrasp/io/pcd.hpp"

#ifndef SURFGRASP_SHARED_DATA_DIR
#define SURFGRASP_SHARED_DATA_DIR "../shared/data"
#endif

using namespace surfgrasp;
using namespace surfgrasp::io;

namespace {

constexpr Encoding all_encodings[] = {Encoding::ascii, Encoding::binary,
                                      Encoding::binary_compressed};


IoResult read_text(const std::string& text, Cloud& out, const std::string& name = "bad.pcd") {
  return read_pcd_buffer(reinterpret_cast<const std::uint8_t*>(text.data()), text.size(), name,
                         out);
}

// A cloud that must survive a failed read unchanged.
Cloud sentinel() {
  Cloud c;
  c.fields = {{"sentinel", 'U', 1, 1}};
  c.width = 2;
  c.height = 1;
  c.data = {7, 9};
  return c;
}

// Reading `text` must fail with a message "bad.pcd: ..." containing `reason`.
void expect_rejected(const std::string& text, const std::string& reason) {
  Cloud out = sentinel();
  const IoResult r = read_text(text, out);
  INFO("message: " << r.message);
  REQUIRE_FALSE(r.ok);
  REQUIRE_FALSE(static_cast<bool>(r));
  CHECK(r.message.rfind("bad.pcd: ", 0) == 0);
  CHECK(r.message.find(reason) != std::string::npos);
  CHECK(out == sentinel());
}

Cloud round_trip(const Cloud& c, Encoding enc) {
  std::string bytes;
  const IoResult w = write_pcd_buffer(c, enc, bytes, "rt.pcd");
  INFO("write: " << w.message);
  REQUIRE(w.ok);
  Cloud back;
  const IoResult r = read_text(bytes, back, "rt.pcd");
  INFO("read: " << r.message << " encoding " << to_string(enc));
  REQUIRE(r.ok);
  return back;
}

std::string header(const std::string& fields,
                   const std::string& size,
                   const std::string& type,
                   const std::string& count,
                   std::uint32_t points,
                   const std::string& data) {
  return "# .PCD v0.7 - Point Cloud Data file format\nVERSION 0.7\nFIELDS " + fields + "\nSIZE " +
         size + "\nTYPE " + type + "\nCOUNT " + count + "\nWIDTH " + std::to_string(points) +
         "\nHEIGHT 1\nVIEWPOINT 0 0 0 1 0 0 0\nPOINTS " + std::to_string(points) + "\nDATA " +
         data + "\n";
}

std::string xyz_header(std::uint32_t points, const std::string& data) {
  return header("x y z", "4 4 4", "F F F", "1 1 1", points, data);
}

template <class T>
void append_le(std::string& s, T v) {
  unsigned char b[sizeof(T)];
  std::memcpy(b, &v, sizeof(T));
  s.append(reinterpret_cast<const char*>(b), sizeof(T));  // test host is little-endian
}

// The simplest valid LZF block: literal runs only (a control byte L - 1, then L <= 32 bytes).
std::string lzf_literals(const std::string& raw) {
  std::string out;
  for (std::size_t i = 0; i < raw.size(); i += 32) {
    const std::size_t len = std::min<std::size_t>(32, raw.size() - i);
    out += static_cast<char>(len - 1);
    out.append(raw, i, len);
  }
  return out;
}

template <class Scalar>
Matrix3X<Scalar> random_points(int n, unsigned seed, int nan_every) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(-3.0, 3.0);
  Matrix3X<Scalar> m(3, n);
  for (int i = 0; i < n; ++i) {
    for (int k = 0; k < 3; ++k) m(k, i) = static_cast<Scalar>(u(rng));
    if (nan_every > 0 && i % nan_every == 0) m.col(i).setConstant(constants::nan<Scalar>);
  }
  return m;
}

}  // namespace

// ------------------------------------------------------------------------------------------------
// Round trips

TEMPLATE_TEST_CASE("pcd: xyz round trips exactly in every encoding", "[io][pcd]", SURFGRASP_SCALARS) {
  const Matrix3X<TestType> pts = random_points<TestType>(200, 42, 7);
  const Cloud c = make_cloud(make_point_span(pts));
  REQUIRE(c.fields.size() == 3);
  CHECK(c.fields[0] == Field{"x", 'F', static_cast<int>(sizeof(TestType)), 1});
  CHECK(c.width == 200);
  CHECK(c.height == 1);
  CHECK_FALSE(c.organized());
  for (const Encoding enc : all_encodings) {
    const Cloud back = round_trip(c, enc);
    CHECK(back == c);
    const Matrix3X<TestType> again = back.xyz<TestType>();
    REQUIRE(again.cols() == pts.cols());
    for (int i = 0; i < pts.cols(); ++i) {
      for (int k = 0; k < 3; ++k) {
        if (std::isnan(pts(k, i))) {
          CHECK(std::isnan(again(k, i)));
        } else {
          CHECK(again(k, i) == pts(k, i));
        }
      }
    }
  }
}

TEMPLATE_TEST_CASE("pcd: organized clouds keep width, height and viewpoint",
                   "[io][pcd]",
                   SURFGRASP_SCALARS) {
  const Matrix3X<TestType> pts = random_points<TestType>(12, 3, 5);
  Cloud c = make_cloud(make_point_span(pts), 4, 3);
  CHECK(c.width == 4);
  CHECK(c.height == 3);
  CHECK(c.organized());
  c.viewpoint = {0.1, -2.5, 1.0 / 3.0, 0.70710678118654752, 0.0, 0.70710678118654752, -0.0};
  for (const Encoding enc : all_encodings) {
    const Cloud back = round_trip(c, enc);
    CHECK(back == c);
    CHECK(back.organized());
    CHECK(std::signbit(back.viewpoint[6]));
  }
}

TEST_CASE("pcd: make_cloud falls back to one row when width * height is wrong", "[io][pcd]") {
  const Matrix3X<float> pts = random_points<float>(10, 1, 0);
  const Cloud c = make_cloud(make_point_span(pts), 3, 3);
  CHECK(c.width == 10);
  CHECK(c.height == 1);
  CHECK(c.data.size() == 10 * 12);
}

TEST_CASE("pcd: every field type, multi-count fields and padding round trip", "[io][pcd]") {
  const int n = 9;
  const Matrix3X<float> pts = random_points<float>(n, 11, 4);
  Cloud c = make_cloud(make_point_span(pts), 3, 3);
  std::vector<std::uint32_t> rgba(n);
  std::vector<float> fpfh(static_cast<std::size_t>(n) * 33);
  std::vector<std::int8_t> i1(n);
  std::vector<std::int16_t> i2(n);
  std::vector<std::int32_t> i4(n);
  std::vector<std::int64_t> i8(n);
  std::vector<std::uint8_t> pad(static_cast<std::size_t>(n) * 3);
  std::vector<std::uint16_t> u2(n);
  std::vector<std::uint64_t> u8(n);
  std::vector<double> f8(n);
  const double f8_values[] = {0.0,
                              -0.0,
                              1e-310,
                              -1.7976931348623157e308,
                              std::numeric_limits<double>::infinity(),
                              -std::numeric_limits<double>::infinity(),
                              0.1,
                              1.0 / 3.0,
                              std::numeric_limits<double>::quiet_NaN()};
  for (int i = 0; i < n; ++i) {
    rgba[i] = i == 0 ? 0xffffffffu : static_cast<std::uint32_t>(0xff000000u + 0x010203u * i);
    for (int k = 0; k < 33; ++k) fpfh[i * 33 + k] = static_cast<float>(i * 33 + k) / 7.0f;
    i1[i] = static_cast<std::int8_t>(i == 0 ? -128 : (i == 1 ? 127 : -i));
    i2[i] = static_cast<std::int16_t>(i == 0 ? -32768 : 32767 - i);
    i4[i] = i == 0 ? std::numeric_limits<std::int32_t>::min() : 100000 * i;
    i8[i] = i == 0 ? std::numeric_limits<std::int64_t>::min()
                   : std::numeric_limits<std::int64_t>::max() - i;
    u2[i] = static_cast<std::uint16_t>(65535 - i);
    u8[i] = std::numeric_limits<std::uint64_t>::max() - static_cast<std::uint64_t>(i);
    f8[i] = f8_values[i];
  }
  fpfh[5] = 1e-42f;  // subnormal float
  fpfh[6] = -0.0f;
  REQUIRE(add_field(c, "rgba", Span<const std::uint32_t>(rgba)) == Status::ok);
  REQUIRE(add_field(c, "fpfh", Span<const float>(fpfh), 33) == Status::ok);
  REQUIRE(add_field(c, "_", Span<const std::uint8_t>(pad), 3) == Status::ok);
  REQUIRE(add_field(c, "i1", Span<const std::int8_t>(i1)) == Status::ok);
  REQUIRE(add_field(c, "i2", Span<const std::int16_t>(i2)) == Status::ok);
  REQUIRE(add_field(c, "i4", Span<const std::int32_t>(i4)) == Status::ok);
  REQUIRE(add_field(c, "i8", Span<const std::int64_t>(i8)) == Status::ok);
  REQUIRE(add_field(c, "u2", Span<const std::uint16_t>(u2)) == Status::ok);
  REQUIRE(add_field(c, "u8", Span<const std::uint64_t>(u8)) == Status::ok);
  REQUIRE(add_field(c, "f8", Span<const double>(f8)) == Status::ok);
  REQUIRE(add_field(c, "_", Span<const std::uint8_t>(pad), 3) == Status::ok);  // padding twice
  CHECK(c.point_size() == 12 + 4 + 132 + 3 + 1 + 2 + 4 + 8 + 2 + 8 + 8 + 3);
  CHECK(c.field_index("fpfh") == 4);
  CHECK(c.field_offset(4) == 16);

  for (const Encoding enc : all_encodings) {
    const Cloud back = round_trip(c, enc);
    CHECK(back == c);
    CHECK(back.values("rgba")[0] == 4294967295.0);
    CHECK(back.values("fpfh", 32)[1] == static_cast<double>(static_cast<float>(65) / 7.0f));
    CHECK(back.values("i1")[0] == -128.0);
    CHECK(back.values("i8")[1] == static_cast<double>(std::numeric_limits<std::int64_t>::max()));
    CHECK(back.values("f8")[4] == std::numeric_limits<double>::infinity());
    CHECK(back.values("fpfh", 33).empty());
    CHECK(back.values("missing").empty());
  }
}

TEST_CASE("pcd: add_field rejects bad arguments and leaves the cloud alone", "[io][pcd]") {
  const Matrix3X<float> pts = random_points<float>(4, 2, 0);
  Cloud c = make_cloud(make_point_span(pts));
  const Cloud before = c;
  const std::vector<float> three(3), four(4), eight(8);
  CHECK(add_field(c, "v", Span<const float>(three)) == Status::invalid_argument);
  CHECK(add_field(c, "v", Span<const float>(four), 2) == Status::invalid_argument);
  CHECK(add_field(c, "x", Span<const float>(four)) == Status::invalid_argument);
  CHECK(add_field(c, "", Span<const float>(four)) == Status::invalid_argument);
  CHECK(add_field(c, "a b", Span<const float>(four)) == Status::invalid_argument);
  CHECK(add_field(c, "v", Span<const float>(eight), 0) == Status::invalid_argument);
  CHECK(c == before);
  CHECK(add_field(c, "v", Span<const float>(eight), 2) == Status::ok);
  CHECK(c.fields.back() == Field{"v", 'F', 4, 2});
}

TEST_CASE("pcd: NaN is written as nan and binary keeps NaN bit patterns", "[io][pcd]") {
  Matrix3X<float> pts(3, 2);
  pts.col(0) << 1.0f, -0.0f, constants::nan<float>;
  pts.col(1) << constants::nan<float>, 1e-45f, 3.4028235e38f;
  const Cloud c = make_cloud(make_point_span(pts));
  std::string text;
  REQUIRE(write_pcd_buffer(c, Encoding::ascii, text).ok);
  CHECK(text.find("\nDATA ascii\n1 -0 nan\nnan 1e-45 3.4028235e+38\n") != std::string::npos);

  // A NaN with a payload and its sign set survives binary and binary_compressed bit for bit.
  Cloud odd = c;
  const std::uint32_t payload = 0xffc01234u;
  std::memcpy(odd.data.data() + 4, &payload, 4);
  CHECK(round_trip(odd, Encoding::binary) == odd);
  CHECK(round_trip(odd, Encoding::binary_compressed) == odd);
  // ascii has one NaN spelling: it reads back as the canonical quiet NaN.
  const Cloud back = round_trip(odd, Encoding::ascii);
  std::uint32_t bits = 0;
  std::memcpy(&bits, back.data.data() + 4, 4);
  CHECK(bits == 0x7fc00000u);
}

TEST_CASE("pcd: empty clouds round trip", "[io][pcd]") {
  const Matrix3X<double> none(3, 0);
  const Cloud c = make_cloud(make_point_span(none));
  CHECK(c.size() == 0);
  for (const Encoding enc : all_encodings) CHECK(round_trip(c, enc) == c);
}

TEST_CASE("pcd: write_pcd and read_pcd go through files; read_cloud picks by name", "[io][pcd]") {
  const Matrix3X<float> pts = random_points<float>(50, 9, 6);
  const Cloud c = make_cloud(make_point_span(pts));
  const auto dir = std::filesystem::temp_directory_path();
  const std::string path = (dir / "surfgrasp_test_io_roundtrip.PCD").string();
  const std::string plain = (dir / "surfgrasp_test_io_roundtrip_noext").string();
  for (const Encoding enc : all_encodings) {
    REQUIRE(write_pcd(path, c, enc).ok);
    Cloud back;
    REQUIRE(read_pcd(path, back).ok);
    CHECK(back == c);
    Cloud any;
    REQUIRE(read_cloud(path, any).ok);  // upper-case extension
    CHECK(any == c);
    REQUIRE(write_pcd(plain, c, enc).ok);
    Cloud sniffed;
    const IoResult r = read_cloud(plain, sniffed);  // no extension: sniffs "# .PCD"
    INFO(r.message);
    REQUIRE(r.ok);
    CHECK(sniffed == c);
  }
  std::filesystem::remove(path);
  std::filesystem::remove(plain);
}

TEST_CASE("pcd: ascii parsing accepts comments, CRLF, blank lines and nan/inf spellings",
          "[io][pcd]") {
  const std::string text =
      "# a comment\r\nVERSION .7\r\nFIELDS x y z\r\n\r\n# another\r\nSIZE 4 4 4\r\nTYPE F F F\r\n"
      "WIDTH 3\r\nHEIGHT 1\r\nPOINTS 3\r\nDATA ascii\r\n"
      "1 +2.5 -3e2\r\n\r\nNaN nan -inf\r\n  Infinity\t.5   1.  \r\n\r\n";
  Cloud c;
  const IoResult r = read_text(text, c, "ok.pcd");
  INFO(r.message);
  REQUIRE(r.ok);
  const Matrix3X<double> m = c.xyz<double>();
  REQUIRE(m.cols() == 3);
  CHECK(m(0, 0) == 1.0);
  CHECK(m(1, 0) == 2.5);
  CHECK(m(2, 0) == -300.0);
  CHECK(std::isnan(m(0, 1)));
  CHECK(std::isnan(m(1, 1)));
  CHECK(m(2, 1) == -std::numeric_limits<double>::infinity());
  CHECK(m(0, 2) == std::numeric_limits<double>::infinity());
  CHECK(m(1, 2) == 0.5);
  CHECK(c.viewpoint == std::array<double, 7>{0, 0, 0, 1, 0, 0, 0});
}

TEST_CASE("pcd: old versions: COUNT, WIDTH, HEIGHT and VIEWPOINT may be missing", "[io][pcd]") {
  Cloud c;
  // v0.5 style: COLUMNS, POINTS only.
  REQUIRE(read_text("VERSION .5\nCOLUMNS x y z\nSIZE 4 4 4\nTYPE F F F\nPOINTS 2\nDATA ascii\n"
                    "1 2 3\n4 5 6\n",
                    c, "old.pcd")
              .ok);
  CHECK(c.width == 2);
  CHECK(c.height == 1);
  CHECK(c.fields[2] == Field{"z", 'F', 4, 1});
  // v0.6: WIDTH and HEIGHT, no VIEWPOINT, no POINTS.
  REQUIRE(read_text("VERSION 0.6\nFIELDS x y z\nSIZE 8 8 8\nTYPE F F F\nCOUNT 1 1 1\nWIDTH 1\n"
                    "HEIGHT 2\nDATA ascii\n1 2 3\n4 5 6\n",
                    c, "old.pcd")
              .ok);
  CHECK(c.width == 1);
  CHECK(c.height == 2);
  CHECK(c.xyz<double>()(2, 1) == 6.0);
  // No VERSION line at all, WIDTH without HEIGHT.
  REQUIRE(
      read_text("FIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nWIDTH 1\nDATA ascii\n1 2 3\n", c, "old.pcd")
          .ok);
  CHECK(c.size() == 1);
}

TEST_CASE("pcd: PCL-style padding fields in a binary file", "[io][pcd]") {
  // PCL's PointXYZ is stored with a 4-byte pad field called "_".
  std::string text = header("x y z _", "4 4 4 1", "F F F U", "1 1 1 4", 2, "binary");
  for (int i = 0; i < 2; ++i) {
    append_le(text, 1.0f + i);
    append_le(text, 2.0f + i);
    append_le(text, 3.0f + i);
    append_le(text, std::uint32_t{0});
  }
  Cloud c;
  REQUIRE(read_text(text, c, "pad.pcd").ok);
  CHECK(c.point_size() == 16);
  CHECK(c.fields[3] == Field{"_", 'U', 1, 4});
  CHECK(c.xyz<float>()(2, 1) == 4.0f);
}

TEST_CASE("pcd: binary_compressed stores each field's values in turn", "[io][pcd]") {
  // Built by hand (not by our writer): x values, then rgba values, as an LZF block.
  const std::vector<float> xs = {1.5f, -2.0f, 3.25f};
  const std::vector<std::uint32_t> rgba = {0x11223344u, 0x55667788u, 0x99aabbccu};
  std::string soa;
  for (float x : xs) append_le(soa, x);
  for (std::uint32_t v : rgba) append_le(soa, v);
  const std::string packed = lzf_literals(soa);
  std::string text = header("x rgba", "4 4", "F U", "1 1", 3, "binary_compressed");
  append_le(text, static_cast<std::uint32_t>(packed.size()));
  append_le(text, static_cast<std::uint32_t>(soa.size()));
  text += packed;
  text.append(100, '\0');  // PCL pads its files with zeros; ignored
  Cloud c;
  const IoResult r = read_text(text, c, "soa.pcd");
  INFO(r.message);
  REQUIRE(r.ok);
  CHECK(c.values("x") == std::vector<double>{1.5, -2.0, 3.25});
  CHECK(c.values("rgba") ==
        std::vector<double>{double(0x11223344u), double(0x55667788u), double(0x99aabbccu)});
  CHECK_FALSE(c.has_xyz());
  CHECK(c.xyz<float>().cols() == 0);
}

// ------------------------------------------------------------------------------------------------
// The shared real clouds (skipped when ../shared/data is absent)

namespace {

// Reads a shared file, checks the basics, and checks it re-encodes exactly in every encoding.
bool read_shared(const char* name, Cloud& c) {
  if (!test::shared_present(name)) return false;
  const IoResult r = read_pcd(test::shared_path(name), c);
  INFO(r.message);
  REQUIRE(r.ok);
  CHECK(c.data.size() == c.size() * c.point_size());
  for (const Encoding enc : all_encodings) CHECK(round_trip(c, enc) == c);
  return true;
}

// Every finite point must lie within a few metres of the sensor: a wrong layout gives garbage.
void check_plausible(const Cloud& c, std::size_t min_finite) {
  const Matrix3X<float> m = c.xyz<float>();
  std::size_t finite = 0;
  for (Eigen::Index i = 0; i < m.cols(); ++i) {
    if (!is_finite_point(m.col(i))) continue;
    ++finite;
    CHECK(m.col(i).cwiseAbs().maxCoeff() < 10.0f);
  }
  CHECK(finite >= min_finite);
}

}  // namespace

TEST_CASE("pcd: shared milk.pcd (binary_compressed, 13704 points)", "[io][pcd][data]") {
  Cloud c;
  if (!read_shared("milk.pcd", c)) return;
  CHECK(c.size() == 13704);
  CHECK(c.width == 13704);
  CHECK(c.height == 1);
  CHECK(c.has_xyz());
  CHECK_FALSE(c.has_normals());
  check_plausible(c, 13704);
}

TEST_CASE("pcd: shared table scenes (binary_compressed, organized 640x480)", "[io][pcd][data]") {
  for (const char* name :
       {"table_scene_mug_stereo_textured.pcd", "milk_cartoon_all_small_clorox.pcd"}) {
    INFO(name);
    Cloud c;
    if (!read_shared(name, c)) continue;
    CHECK(c.width == 640);
    CHECK(c.height == 480);
    CHECK(c.organized());
    CHECK(c.size() == 307200);
    REQUIRE(c.field_index("rgba") == 3);
    CHECK(c.fields[3] == Field{"rgba", 'U', 4, 1});
    const Matrix3X<double> m = c.xyz<double>();
    std::size_t nan = 0;
    for (Eigen::Index i = 0; i < m.cols(); ++i) nan += std::isnan(m(2, i)) ? 1 : 0;
    CHECK(nan > 0);
    check_plausible(c, 100000);
  }
}

TEST_CASE("pcd: shared sac_plane_test.pcd (ascii with normals, 3283 points)", "[io][pcd][data]") {
  Cloud c;
  if (!read_shared("sac_plane_test.pcd", c)) return;
  CHECK(c.size() == 3283);
  CHECK(c.height == 1);
  CHECK(c.has_normals());
  CHECK(c.fields.size() == 7);
  const Matrix3X<float> p = c.xyz<float>();
  const Matrix3X<float> nrm = c.normals<float>();
  CHECK(p(0, 0) == 1.068f);
  CHECK(p(1, 0) == 0.094720997f);
  CHECK(nrm(2, 0) == -0.73345655f);
  std::size_t unit = 0;
  for (Eigen::Index i = 0; i < nrm.cols(); ++i) {
    if (!is_finite_point(nrm.col(i))) continue;  // the file has NaN normals too
    CHECK(std::abs(nrm.col(i).norm() - 1.0f) < 1e-3f);
    ++unit;
  }
  CHECK(unit > 3000);
}

// ------------------------------------------------------------------------------------------------
// Rejections: one per error path

TEST_CASE("pcd: header errors", "[io][pcd][errors]") {
  SECTION("unknown keyword") {
    expect_rejected("VERSION 0.7\nFOO 1\n", "unknown header keyword 'FOO' on line 2");
  }
  SECTION("missing DATA") {
    expect_rejected("VERSION 0.7\nFIELDS x\nSIZE 4\nTYPE F\nWIDTH 1\n", "missing DATA line");
  }
  SECTION("empty input") { expect_rejected("", "missing DATA line"); }
  SECTION("missing FIELDS") {
    expect_rejected("SIZE 4\nTYPE F\nWIDTH 1\nDATA ascii\n1\n", "missing FIELDS line");
  }
  SECTION("missing SIZE") {
    expect_rejected("FIELDS x\nTYPE F\nWIDTH 1\nDATA ascii\n1\n", "missing SIZE line");
  }
  SECTION("missing TYPE") {
    expect_rejected("FIELDS x\nSIZE 4\nWIDTH 1\nDATA ascii\n1\n", "missing TYPE line");
  }
  SECTION("missing WIDTH and POINTS") {
    expect_rejected("FIELDS x\nSIZE 4\nTYPE F\nDATA ascii\n1\n", "missing WIDTH and POINTS");
  }
  SECTION("HEIGHT without WIDTH") {
    expect_rejected("FIELDS x\nSIZE 4\nTYPE F\nHEIGHT 1\nPOINTS 1\nDATA ascii\n1\n",
                    "HEIGHT on line 4 without a WIDTH line");
  }
  SECTION("duplicate line") {
    expect_rejected("FIELDS x\nFIELDS y\n", "duplicate FIELDS line on line 2 (first on line 1)");
  }
  SECTION("empty FIELDS") { expect_rejected("FIELDS\n", "FIELDS on line 1 names no field"); }
  SECTION("duplicate field name") {
    expect_rejected(header("x y x", "4 4 4", "F F F", "1 1 1", 0, "ascii"),
                    "duplicate field 'x' in FIELDS on line 3");
  }
  SECTION("SIZE length mismatch") {
    expect_rejected(header("x y z", "4 4", "F F F", "1 1 1", 0, "ascii"),
                    "SIZE on line 4 has 2 values but FIELDS on line 3 names 3 fields");
  }
  SECTION("TYPE length mismatch") {
    expect_rejected(header("x y z", "4 4 4", "F F F F", "1 1 1", 0, "ascii"),
                    "TYPE on line 5 has 4 values but FIELDS on line 3 names 3 fields");
  }
  SECTION("COUNT length mismatch") {
    expect_rejected(header("x y z", "4 4 4", "F F F", "1", 0, "ascii"),
                    "COUNT on line 6 has 1 values but FIELDS on line 3 names 3 fields");
  }
  SECTION("invalid SIZE") {
    expect_rejected(header("x y z", "4 3 4", "F F F", "1 1 1", 0, "ascii"),
                    "invalid SIZE '3' for field 'y' on line 4");
  }
  SECTION("unknown TYPE") {
    expect_rejected(header("x y z", "4 4 4", "F D F", "1 1 1", 0, "ascii"),
                    "unknown TYPE 'D' for field 'y' on line 5");
  }
  SECTION("invalid size for type") {
    expect_rejected(header("x y z", "4 4 2", "F F F", "1 1 1", 0, "ascii"),
                    "invalid size 2 for TYPE F of field 'z'");
  }
  SECTION("invalid COUNT") {
    expect_rejected(header("x y z", "4 4 4", "F F F", "1 0 1", 0, "ascii"),
                    "invalid COUNT '0' for field 'y' on line 6");
  }
  SECTION("WIDTH * HEIGHT != POINTS") {
    expect_rejected("FIELDS x\nSIZE 4\nTYPE F\nWIDTH 4\nHEIGHT 3\nPOINTS 11\nDATA ascii\n",
                    "WIDTH * HEIGHT = 4 * 3 = 12 does not match POINTS 11 on line 6");
  }
  SECTION("WIDTH not a number") {
    expect_rejected("FIELDS x\nWIDTH -1\n", "invalid WIDTH '-1' on line 2");
  }
  SECTION("WIDTH out of range") {
    expect_rejected("FIELDS x\nWIDTH 4294967296\n", "invalid WIDTH '4294967296' on line 2");
  }
  SECTION("POINTS out of range") {
    expect_rejected("FIELDS x\nPOINTS 99999999999999999999999\n",
                    "invalid POINTS '99999999999999999999999' on line 2");
  }
  SECTION("data size overflows") {
    expect_rejected(
        "FIELDS a b\nSIZE 8 8\nTYPE F F\nCOUNT 16777216 16777216\nWIDTH 4294967295\n"
        "HEIGHT 4294967295\nDATA binary\n",
        "data size overflows: 18446744065119617025 points of 268435456 bytes");
  }
  SECTION("COUNT too large") {
    expect_rejected(header("x", "4", "F", "99999999999", 0, "ascii"),
                    "invalid COUNT '99999999999' for field 'x'");
  }
  SECTION("VIEWPOINT with a bad value") {
    expect_rejected("VIEWPOINT 0 0 0 1 0 0 zero\n", "invalid VIEWPOINT value 'zero' on line 1");
  }
  SECTION("VIEWPOINT with too few values") {
    expect_rejected("VIEWPOINT 0 0 0 1\n", "VIEWPOINT on line 1 has 4 values, expected 7");
  }
  SECTION("unsupported VERSION") {
    expect_rejected("VERSION 0.8\n", "unsupported VERSION '0.8' on line 1");
  }
  SECTION("unknown DATA kind") {
    expect_rejected(header("x", "4", "F", "1", 1, "binary_lzma"),
                    "unknown DATA kind 'binary_lzma' on line 11");
  }
  SECTION("DATA with extra token") {
    expect_rejected(header("x", "4", "F", "1", 1, "binary extra"),
                    "DATA on line 11 has 2 values, expected 1");
  }
}

TEST_CASE("pcd: ascii data errors", "[io][pcd][errors]") {
  SECTION("extra token") {
    expect_rejected(xyz_header(2, "ascii") + "1 2 3\n4 5 6 7\n",
                    "expected 3 values on line 13 (point 1), found 4");
  }
  SECTION("missing token") {
    expect_rejected(xyz_header(2, "ascii") + "1 2\n4 5 6\n",
                    "expected 3 values on line 12 (point 0), found 2");
  }
  SECTION("unparsable number") {
    expect_rejected(xyz_header(1, "ascii") + "1 2.5.1 3\n",
                    "unparsable number '2.5.1' for field 'y' (F 4) on line 12 (point 0)");
  }
  SECTION("hex is not a number") {
    expect_rejected(xyz_header(1, "ascii") + "1 0x10 3\n", "unparsable number '0x10'");
  }
  SECTION("double sign") {
    expect_rejected(xyz_header(1, "ascii") + "1 +-2 3\n", "unparsable number '+-2'");
  }
  SECTION("float overflow") {
    expect_rejected(xyz_header(1, "ascii") + "1 2 1e39\n",
                    "number '1e39' out of range for field 'z' (F 4)");
  }
  SECTION("integer out of range (U 1)") {
    expect_rejected(header("r", "1", "U", "1", 1, "ascii") + "256\n",
                    "integer '256' out of range for field 'r' (U 1) on line 12 (point 0)");
  }
  SECTION("integer out of range (I 1)") {
    expect_rejected(header("r", "1", "I", "1", 1, "ascii") + "-129\n",
                    "integer '-129' out of range for field 'r' (I 1)");
  }
  SECTION("negative unsigned") {
    expect_rejected(header("rgba", "4", "U", "1", 1, "ascii") + "-1\n",
                    "integer '-1' out of range for field 'rgba' (U 4)");
  }
  SECTION("I 8 overflow") {
    expect_rejected(header("t", "8", "I", "1", 1, "ascii") + "9223372036854775808\n",
                    "integer '9223372036854775808' out of range for field 't' (I 8)");
  }
  SECTION("fraction in an integer field") {
    expect_rejected(header("label", "4", "I", "1", 1, "ascii") + "1.5\n",
                    "unparsable number '1.5' for field 'label' (I 4)");
  }
  SECTION("multi-count field names the component") {
    expect_rejected(header("h", "4", "F", "3", 1, "ascii") + "1 2 x\n",
                    "unparsable number 'x' for field 'h'[2] (F 4)");
  }
  SECTION("truncated") {
    expect_rejected(xyz_header(3, "ascii") + "1 2 3\n4 5 6\n",
                    "truncated ascii data: expected 3 points after the header, found 2");
  }
  SECTION("lying POINTS does not allocate") {
    // 32 GB: beyond a 32-bit size_t (armhf), where the header alone is refused.
    expect_rejected("FIELDS x\nSIZE 8\nTYPE F\nWIDTH 4000000000\nDATA ascii\n1\n",
                    sizeof(std::size_t) < 8 ? "data size overflows: 4000000000 points of 8 bytes"
                                            : "truncated ascii data: expected 4000000000 points after the header, found 1");
  }
  SECTION("data after the last point") {
    expect_rejected(xyz_header(1, "ascii") + "1 2 3\n4 5 6\n",
                    "unexpected data after the last point (1 points) on line 13");
  }
}

TEST_CASE("pcd: binary data errors", "[io][pcd][errors]") {
  SECTION("truncated") {
    expect_rejected(xyz_header(2, "binary") + std::string(10, '\0'),
                    "truncated binary data: expected 24 bytes after the header, found 10");
  }
  SECTION("lying POINTS") {
    expect_rejected(xyz_header(4000000000u, "binary") + std::string(12, '\0'),
                    sizeof(std::size_t) < 8 ? "data size overflows: 4000000000 points of 12 bytes"
                                            : "truncated binary data: expected 48000000000 bytes after the header, "
                                              "found 12");
  }
  SECTION("width x height past 2^32 is counted, never wrapped") {
    // 65536 x 65537 = 2^32 + 65536 points: a 32-bit size_t would wrap the count to 65536, the
    // bytes that follow. Refused either way: truncated (64-bit), or too large to hold (32-bit).
    expect_rejected("FIELDS v\nSIZE 1\nTYPE U\nCOUNT 1\nWIDTH 65536\nHEIGHT 65537\nDATA binary\n" +
                        std::string(65536, '\0'),
                    sizeof(std::size_t) < 8 ? "data size overflows: 4295032832 points of 1 bytes"
                                            : "truncated binary data: expected 4295032832 bytes");
  }
  SECTION("trailing bytes") {
    expect_rejected(xyz_header(1, "binary") + std::string(13, '\0'),
                    "1 unexpected bytes after the binary data");
  }
}

TEST_CASE("pcd: binary_compressed data errors", "[io][pcd][errors]") {
  const std::string head = xyz_header(2, "binary_compressed");
  auto sizes = [](std::uint32_t comp, std::uint32_t uncomp) {
    std::string s;
    append_le(s, comp);
    append_le(s, uncomp);
    return s;
  };
  SECTION("no size header") {
    expect_rejected(head + "abc",
                    "truncated binary_compressed data: expected an 8-byte size header at byte");
  }
  SECTION("uncompressed size does not match the header") {
    expect_rejected(head + sizes(4, 25) + "abcd", "binary_compressed uncompressed size 25 (byte");
  }
  SECTION("compressed size beyond the end of the file") {
    expect_rejected(head + sizes(1000, 24) + "abcde", "compressed size 1000 (byte " +
                                                          std::to_string(head.size()) +
                                                          ") exceeds the 5 bytes that follow");
  }
  SECTION("impossible expansion") {
    const std::string big = header("x", "8", "F", "1", 1000, "binary_compressed");
    expect_rejected(big + sizes(1, 8000) + "a",
                    "bad LZF block: 1 compressed bytes cannot hold 8000 uncompressed bytes");
  }
  SECTION("corrupt LZF data") {
    // 0xe0 starts a back-reference with nothing before it to refer to.
    expect_rejected(
        head + sizes(3, 24) + std::string("\xe0\x10\x00", 3),
        "bad LZF block at byte " + std::to_string(head.size() + 8) + ": corrupt compressed data");
  }
  SECTION("LZF data decompresses short") {
    // A literal run of 4 bytes where 24 are promised.
    expect_rejected(head + sizes(5, 24) +
                        std::string("\x03"
                                    "abcd",
                                    5),
                    "bad LZF block at byte " + std::to_string(head.size() + 8) +
                        ": decompressed 4 bytes, expected 24");
  }
  SECTION("compressed bytes for an empty cloud") {
    expect_rejected(xyz_header(0, "binary_compressed") + sizes(2, 0) + "ab",
                    "bad LZF block: 2 compressed bytes for an empty cloud");
  }
}

TEST_CASE("pcd: file errors name the path", "[io][pcd][errors]") {
  Cloud out = sentinel();
  const IoResult r = read_pcd("/nonexistent/dir/cloud.pcd", out);
  REQUIRE_FALSE(r.ok);
  CHECK(r.message.rfind("/nonexistent/dir/cloud.pcd: cannot open file: ", 0) == 0);
  CHECK(out == sentinel());
  const IoResult w =
      write_pcd("/nonexistent/dir/cloud.pcd", make_cloud(make_point_span(Matrix3X<float>(3, 0))),
                Encoding::binary);
  REQUIRE_FALSE(w.ok);
  CHECK(w.message.rfind("/nonexistent/dir/cloud.pcd: cannot create file", 0) == 0);
  Cloud any = sentinel();
  const std::string garbage = "hello world";
  const IoResult g = read_cloud_buffer(reinterpret_cast<const std::uint8_t*>(garbage.data()),
                                       garbage.size(), "mystery.bin", any);
  REQUIRE_FALSE(g.ok);
  CHECK(g.message.rfind("mystery.bin: unknown file format", 0) == 0);
  CHECK(any == sentinel());
}

TEST_CASE("pcd: the writer rejects invalid clouds", "[io][pcd][errors]") {
  const Matrix3X<float> pts = random_points<float>(3, 5, 0);
  const Cloud good = make_cloud(make_point_span(pts));
  std::string out = "unchanged";
  auto rejected = [&](const Cloud& c, const std::string& reason) {
    const IoResult r = write_pcd_buffer(c, Encoding::binary, out, "w.pcd");
    INFO(r.message);
    REQUIRE_FALSE(r.ok);
    CHECK(r.message.rfind("w.pcd: cannot write: ", 0) == 0);
    CHECK(r.message.find(reason) != std::string::npos);
    CHECK(out == "unchanged");
  };
  Cloud c = good;
  c.data.pop_back();
  rejected(c, "cloud data has 35 bytes, expected width * height * point size = 3 * 1 * 12");
  c = good;
  c.fields[1].size = 2;
  rejected(c, "field 1 'y' has invalid type F 2");
  c = good;
  c.fields[0].name = "x y";
  rejected(c, "field 0 'x y' has white space");
  c = good;
  c.fields[2].count = 0;
  rejected(c, "field 2 'z' has invalid count 0");
  c = good;
  c.fields.clear();
  rejected(c, "cloud has no fields");
  c = good;
  c.fields[2].name = "x";
  rejected(c, "duplicate field 2 'x'");
}
