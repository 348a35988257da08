// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: 2026 surfgrasp contributors
//
// libFuzzer entry point for the simulator's OBJ reader. Any input must be either rejected with a
// message naming the input and nothing written, or accepted as a mesh whose triangles index its
// vertices; an accepted mesh with area is built into a MeshSurface, ray cast and sampled.
//
// Run: ./fuzz_obj tests/fuzz/corpus/obj -max_len=65536 -timeout=5 -rss_limit_mb=1024

#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <string>

#include "surfgrasp/sim/mesh.hpp"

namespace {

void require(bool ok) {
  if (!ok) std::abort();
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace surfgrasp::sim;
  const std::string name = "fuzz.obj";
  TriangleMesh m;
  m.vertices.resize(3, 1);  // sentinel: must survive a rejection
  const surfgrasp::io::IoResult r = parse_obj(reinterpret_cast<const char*>(data), size, name, m);
  if (!r) {
    require(r.message.compare(0, name.size() + 2, name + ": ") == 0);
    require(m.vertices.cols() == 1 && m.triangles.empty());
    return 0;
  }
  require(!m.triangles.empty());
  for (const Eigen::Vector3i& f : m.triangles) {
    require((f.array() >= 0).all() && (f.array() < m.vertices.cols()).all());
    require(f(0) != f(1) && f(1) != f(2) && f(0) != f(2));
  }
  require(m.vertices.allFinite());
  const auto surface = MeshSurface::build(m);
  if (!surface) return 0;  // no triangle of positive, finite area
  const Eigen::Vector3d c = surface->bounds().center();
  double t;
  Eigen::Vector3d n;
  if (surface->intersect(c + Eigen::Vector3d(0.3, 0.2, 1.0), -Eigen::Vector3d(0.3, 0.2, 1.0).normalized(), 0.0, t, n))
    require(t > 0.0);
  (void)surface->signed_distance(c);
  surfgrasp::Rng rng(1);
  Eigen::Vector3d p;
  surface->sample(rng, p, n);
  require(p.allFinite());
  return 0;
}
