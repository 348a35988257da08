// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: 2026 surfgrasp contributors
// Builds against an installed surfgrasp: normals and exact RSD of a simulated sphere, and a PCD
// round trip through the compiled library; the sphere comes from the simulator (surfgrasp::sim).
#include <cmath>
#include <cstdio>

#include <surfgrasp/sim.hpp>
#include <surfgrasp/surfgrasp.hpp>

int main() {
  using namespace surfgrasp;
  sim::Rng rng(1);
  const sim::SurfaceSample s = sim::sample_surface(sim::Shape::sphere(0.05), 8000, 0.0, rng);
  const Matrix3Xf pts = s.points.cast<float>();
  NeighborIndex<float> tree;
  if (tree.build(make_point_span(pts)) != Status::ok) return 1;
  const Normals<float> n = estimate_normals(make_point_span(pts), KnnSearch<float>{tree, 30});
  const Rsd<float> r = estimate_rsd(make_point_span(pts), make_point_span(n.normals),
                                    RadiusSearch<float>{tree, 0.02f});
  std::string bytes;
  if (!io::write_pcd_buffer(io::make_cloud<float>(make_point_span(pts)), io::Encoding::binary_compressed, bytes))
    return 1;
  io::Cloud back;
  if (!io::read_pcd_buffer(reinterpret_cast<const std::uint8_t*>(bytes.data()), bytes.size(), "mem", back))
    return 1;
  double sum = 0;
  for (Index i = 0; i < r.r_min.size(); ++i) sum += r.r_min(i);
  const double mean = sum / static_cast<double>(r.r_min.size());
  std::printf("surfgrasp %s: %d normals, mean r_min %.4f m (sphere of 0.05), %zu points read back\n",
              SURFGRASP_VERSION_STRING, n.valid, mean, back.size());
  return std::abs(mean - 0.05) < 0.005 && back.size() == 8000 ? 0 : 1;
}
