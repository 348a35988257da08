// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: 2026 surfgrasp contributors
//
// The support plane's kernels (src/simd/plane_kernels.hpp) against their specifications: every
// length from 0 to 41 (the tails after the four-point packs), NaN and infinite points, unaligned
// arrays and strided frames. The wide versions compute the same expressions in the same order, so
// they are held to 1e-12 relative (integers exactly); on a CPU without AVX2 only the
// specifications run, and the test says so.
#include <cmath>
#include <cstdint>
#include <limits>
#include <random>
#include <vector>

#include "support/catch.hpp"
#include "../../src/simd/cpu.hpp"
#include "../../src/simd/plane_kernels.hpp"

using namespace surfgrasp;

namespace {

constexpr double kRel = 1e-12;

bool close(double a, double b) {
  if (a == b) return true;  // infinities too
  if (std::isnan(a) || std::isnan(b)) return std::isnan(a) && std::isnan(b);
  return std::abs(a - b) <= kRel * std::max(1.0, std::max(std::abs(a), std::abs(b)));
}

// A frame of `n` points as columns `stride` floats apart, starting one float into the buffer (an
// address no vector load is aligned to): a table-like plane near z = 1 with outliers, every
// seventh point NaN, every thirteenth infinite, every eleventh the no-return origin.
struct Frame {
  std::vector<float> buf;
  const float* base = nullptr;
  std::ptrdiff_t stride = 3;
  Frame(std::size_t n, std::ptrdiff_t s, std::mt19937& rng) : stride(s) {
    std::uniform_real_distribution<float> u(-0.5f, 0.5f);
    buf.assign(1 + n * std::size_t(s) + 4, 0.0f);
    float* p = buf.data() + 1;
    for (std::size_t i = 0; i < n; ++i) {
      float* q = p + std::ptrdiff_t(i) * s;
      q[0] = u(rng), q[1] = u(rng), q[2] = 1.0f + (i % 3 == 0 ? u(rng) : 0.003f * u(rng));
      if (i % 7 == 3) q[1] = std::numeric_limits<float>::quiet_NaN();
      if (i % 13 == 5) q[2] = std::numeric_limits<float>::infinity();
      if (i % 11 == 9) q[0] = q[1] = q[2] = 0.0f;
    }
    base = p;
  }
};

const double kPlane[4] = {0.01, -0.02, 0.9997, -1.0};

}  // namespace

TEST_CASE("simd: the CPU is asked once and the answer is stable", "[simd]") {
  const simd::Isa first = simd::isa();
  CHECK(simd::isa() == first);
  CHECK(simd::has(simd::Isa::scalar));
#if !SURFGRASP_SIMD_X86
  CHECK(first == simd::Isa::scalar);
#endif
  if (!simd::has(simd::Isa::avx2)) WARN("this CPU has no AVX2: the plane kernels' specifications alone are tested");
}

TEST_CASE("simd: plane_sums, the specification's lanes", "[simd]") {
  std::mt19937 rng(3);
  std::normal_distribution<double> g(0.0, 0.01);
  for (std::size_t n4 = 0; n4 <= 64; n4 += 4) {
    // One more than needed so that the arrays start unaligned.
    std::vector<double> b(3 * n4 + 1);
    double* xs = b.data() + 1;
    double *ys = xs + n4, *zs = ys + n4;
    for (std::size_t k = 0; k < n4; ++k) {
      xs[k] = 0.3 * g(rng) / 0.01, ys[k] = 0.3 * g(rng) / 0.01, zs[k] = g(rng);
      if (k % 9 == 4) xs[k] = ys[k] = zs[k] = std::numeric_limits<double>::quiet_NaN();  // padding
    }
    const double flat[4] = {0.0, 0.0, 1.0, 0.0};
    simd::PlaneLanes want, got;
    simd::scalar::plane_sums(xs, ys, zs, n4, flat, 0.01, want);
    simd::plane_sums(xs, ys, zs, n4, flat, 0.01, got);
    INFO("n4 " << n4);
    std::int64_t in = 0;
    for (int j = 0; j < 4; ++j) {
      CHECK(got.count[j] == want.count[j]);
      in += want.count[j];
      for (const auto member : {&simd::PlaneLanes::sx, &simd::PlaneLanes::sy, &simd::PlaneLanes::sz,
                                &simd::PlaneLanes::xx, &simd::PlaneLanes::xy, &simd::PlaneLanes::xz,
                                &simd::PlaneLanes::yy, &simd::PlaneLanes::yz, &simd::PlaneLanes::zz})
        CHECK(close((got.*member)[j], (want.*member)[j]));
    }
    // The specification itself: the points within the threshold, NaN never.
    std::int64_t count = 0;
    for (std::size_t k = 0; k < n4; ++k) count += std::abs(zs[k]) < 0.01;
    CHECK(in == count);
  }
}

TEST_CASE("simd: the passes over a float frame, the specifications' values", "[simd]") {
  std::mt19937 rng(5);
  for (const std::ptrdiff_t stride : {3, 4}) {
    for (std::size_t n = 0; n <= 41; ++n) {
      const Frame f(n, stride, rng);
      INFO("stride " << stride << ", n " << n);
      // Indices in a scrambled order, repeats allowed.
      std::vector<Index> idx(n);
      for (std::size_t k = 0; k < n; ++k) idx[k] = static_cast<Index>((k * 7 + 3) % std::max<std::size_t>(n, 1));
      const double shift[3] = {0.1, -0.2, 1.0};
      std::vector<double> a(3 * n + 1), b(3 * n + 1);
      simd::scalar::gather_shifted(f.base, stride, idx.data(), n, shift, a.data() + 1, a.data() + 1 + n,
                                   a.data() + 1 + 2 * n);
      simd::gather_shifted(f.base, stride, idx.data(), n, shift, b.data() + 1, b.data() + 1 + n, b.data() + 1 + 2 * n);
      for (std::size_t k = 1; k <= 3 * n; ++k) CHECK(close(a[k], b[k]));

      std::vector<double> ra(n), rb(n);
      simd::scalar::plane_residuals(f.base, stride, idx.data(), n, kPlane, ra.data());
      simd::plane_residuals(f.base, stride, idx.data(), n, kPlane, rb.data());
      for (std::size_t k = 0; k < n; ++k) {
        CHECK(close(ra[k], rb[k]));
        CHECK((std::isnan(ra[k]) || ra[k] >= 0.0));
      }

      const double e1[3] = {1.0, 0.0, -0.01}, e2[3] = {0.0, 1.0, 0.02};
      std::vector<double> uva(2 * n + 2), uvb(2 * n + 2);
      std::vector<std::uint64_t> ka(n), kb(n);
      const std::int32_t empty[4] = {std::numeric_limits<std::int32_t>::max(), std::numeric_limits<std::int32_t>::min(),
                                     std::numeric_limits<std::int32_t>::max(), std::numeric_limits<std::int32_t>::min()};
      std::int32_t rga[4] = {empty[0], empty[1], empty[2], empty[3]}, rgb[4] = {empty[0], empty[1], empty[2], empty[3]};
      // Only finite points have cells (the support's inliers are finite): the coordinates of the
      // finite ones.
      std::vector<Index> finite;
      for (const Index i : idx) {
        const float* q = f.base + stride * i;
        if (std::isfinite(q[0]) && std::isfinite(q[1]) && std::isfinite(q[2])) finite.push_back(i);
      }
      const std::size_t m = finite.size();
      simd::scalar::plane_coords(f.base, stride, finite.data(), m, e1, e2, 0.02, uva.data() + 1, ka.data(), rga);
      simd::plane_coords(f.base, stride, finite.data(), m, e1, e2, 0.02, uvb.data() + 1, kb.data(), rgb);
      for (std::size_t k = 1; k <= 2 * m; ++k) CHECK(close(uva[k], uvb[k]));
      for (std::size_t k = 0; k < m; ++k) CHECK(ka[k] == kb[k]);
      for (int j = 0; j < 4; ++j) CHECK(rga[j] == rgb[j]);
      for (std::size_t k = 0; k < m; ++k)  // the specification: floor of u / cell
        CHECK(simd::scalar::cell_of(uva[1 + 2 * k], 0.02) == static_cast<std::int32_t>(std::floor(uva[1 + 2 * k] / 0.02)));

      std::vector<Index> ha(n + 1), hb(n + 1);
      const Index begin = n > 5 ? 2 : 0;  // a start that is not a multiple of four
      const std::size_t na = simd::scalar::heights_in_band(f.base, stride, begin, Index(n), kPlane, -0.001, 0.3, ha.data());
      const std::size_t nb = simd::heights_in_band(f.base, stride, begin, Index(n), kPlane, -0.001, 0.3, hb.data());
      REQUIRE(na == nb);
      for (std::size_t k = 0; k < na; ++k) {
        CHECK(ha[k] == hb[k]);
        if (k > 0) CHECK(ha[k] > ha[k - 1]);  // ascending
      }

      std::vector<std::int32_t> rowa(m), rowb(m);
      simd::scalar::patch_rows(uva.data() + 1, m, -0.6, 0.001, 700, rowa.data());
      simd::patch_rows(uva.data() + 1, m, -0.6, 0.001, 700, rowb.data());
      CHECK(rowa == rowb);
      for (const std::int32_t r : rowa) CHECK((r >= 0 && r <= 700));
    }
  }
}

TEST_CASE("simd: patch_rows caps at the last row and floors a rounding below the first", "[simd]") {
  const double uv[10] = {0, -1e-17, 0, 0.0005, 0, 0.0015, 0, 5.0, 0, 0.0999999};
  std::int32_t row[5], want[5] = {0, 0, 1, 99, 99};
  simd::scalar::patch_rows(uv, 5, 0.0, 0.001, 99, row);
  for (int k = 0; k < 5; ++k) CHECK(row[k] == want[k]);
  simd::patch_rows(uv, 5, 0.0, 0.001, 99, row);
  for (int k = 0; k < 5; ++k) CHECK(row[k] == want[k]);
}
