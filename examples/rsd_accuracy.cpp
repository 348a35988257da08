// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: 2026 surfgrasp contributors
// How right are the RSD radii? Both estimators on analytic surfaces (sphere r = 5 cm, cylinder
// r = 3 cm, plane), clean and with Gaussian noise along the normal, 2 cm search radius, normals
// from 1.5 cm balls. Prints a Markdown table (docs/features.md quotes it).
//
//   build/release/examples/rsd_accuracy

#include <algorithm>
#include <cstdio>
#include <vector>

#include <surfgrasp/sim.hpp>
#include <surfgrasp/surfgrasp.hpp>

using namespace surfgrasp;

namespace {

double median(std::vector<double> v) {
  if (v.empty()) return std::nan("");
  std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(v.size() / 2), v.end());
  return v[v.size() / 2];
}

struct Case {
  const char* name;
  sim::Shape shape;
  Index points;
  double keep_half_height;  // cylinder: only points this far from the ends count
};

}  // namespace

int main() {
  const Case cases[] = {
      {"sphere r = 50 mm", sim::Shape::sphere(0.05), 12000, 1.0},
      {"cylinder r = 30 mm", sim::Shape::cylinder(0.03, 0.2, false), 20000, 0.07},
      {"plane", sim::Shape::plane(0.3, 0.3), 20000, 1.0},
  };
  std::printf("| surface | noise (mm) | estimator | median r_min (mm) | median r_max (mm) |\n");
  std::printf("| --- | --- | --- | --- | --- |\n");
  for (const Case& c : cases) {
    for (double noise : {0.0, 0.0003, 0.001}) {
      sim::Rng rng(7);
      const sim::SurfaceSample s = sim::sample_surface(c.shape, c.points, noise, rng);
      const Matrix3Xf pts = s.points.cast<float>();
      const PointSpan<float> span = make_point_span(pts);
      NeighborIndex<float> tree;
      if (tree.build(span) != Status::ok) return 1;
      NormalParams np;
      np.viewpoint = c.shape.type == sim::ShapeType::plane ? Eigen::Vector3d(0, 0, 1) : Eigen::Vector3d::Zero();
      const Normals<float> n = estimate_normals(span, RadiusSearch<float>{tree, 0.015f}, np);
      for (RsdMethod m : {RsdMethod::exact, RsdMethod::pcl}) {
        RsdParams p;
        p.method = m;
        p.radius = 0.02f;
        const Rsd<float> r = estimate_rsd(span, make_point_span(n.normals), RadiusSearch<float>{tree, 0.02f}, p);
        std::vector<double> lo, hi;
        for (Index i = 0; i < pts.cols(); ++i) {
          if (r.point_status[i] != PointStatus::ok) continue;
          if (std::abs(s.points(2, i)) > c.keep_half_height) continue;
          lo.push_back(r.r_min(i));
          hi.push_back(r.r_max(i));
        }
        std::printf("| %s | %.1f | %s | %.1f | %.1f |\n", c.name, noise * 1e3,
                    m == RsdMethod::exact ? "exact" : "pcl", 1e3 * median(lo), 1e3 * median(hi));
      }
    }
  }
  return 0;
}
