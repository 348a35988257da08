// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: 2026 surfgrasp contributors
#include "surfgrasp/sim/shapes.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "implicit.hpp"

namespace surfgrasp::sim {
namespace {


// A uniform point and its normal on the shape, in the shape's frame.
void sample_local(const Shape& s, Rng& rng, Eigen::Vector3d& p, Eigen::Vector3d& n) {
  if (s.type == ShapeType::mesh) {
    if (s.surface) s.surface->sample(rng, p, n);
    else p = n = Eigen::Vector3d::Constant(std::numeric_limits<double>::quiet_NaN());
    return;
  }
  if (s.implicit()) {
    detail::implicit_sample(s, rng, p, n);
    return;
  }
  switch (s.type) {
    case ShapeType::plane: {
      // y before x: see implicit_sample (one draw per statement, in the x86-64 build's order).
      const double v = rng.uniform(-0.5, 0.5);
      const double u = rng.uniform(-0.5, 0.5);
      p = Eigen::Vector3d(u * s.size.x(), v * s.size.y(), 0.0);
      n = Eigen::Vector3d::UnitZ();
      return;
    }
    case ShapeType::sphere: {
      // Uniform on the sphere: z uniform in [-1, 1], azimuth uniform (Archimedes).
      const double z = rng.uniform(-1.0, 1.0);
      const double phi = rng.uniform(0.0, 2.0 * constants::pi<double>);
      const double rho = std::sqrt(std::max(0.0, 1.0 - z * z));
      n = Eigen::Vector3d(rho * std::cos(phi), rho * std::sin(phi), z);
      p = s.size.x() * n;
      return;
    }
    case ShapeType::cylinder: {
      const double r = s.size.x(), h = s.size.y();
      const double side = 2.0 * constants::pi<double> * r * h;
      const double cap = s.capped ? constants::pi<double> * r * r : 0.0;
      const double pick = rng.uniform(0.0, side + 2.0 * cap);
      if (pick < side) {
        const double phi = rng.uniform(0.0, 2.0 * constants::pi<double>);
        n = Eigen::Vector3d(std::cos(phi), std::sin(phi), 0.0);
        p = Eigen::Vector3d(r * n.x(), r * n.y(), rng.uniform(-0.5, 0.5) * h);
      } else {
        const double rad = r * std::sqrt(rng.uniform());
        const double phi = rng.uniform(0.0, 2.0 * constants::pi<double>);
        const double sign = pick < side + cap ? 1.0 : -1.0;
        n = Eigen::Vector3d(0.0, 0.0, sign);
        p = Eigen::Vector3d(rad * std::cos(phi), rad * std::sin(phi), sign * 0.5 * h);
      }
      return;
    }
    case ShapeType::box: {
      const Eigen::Vector3d e = s.size;
      const double axy = e.x() * e.y(), axz = e.x() * e.z(), ayz = e.y() * e.z();
      const double pick = rng.uniform(0.0, 2.0 * (axy + axz + ayz));
      const double sign = rng.uniform() < 0.5 ? -1.0 : 1.0;
      const double u = rng.uniform(-0.5, 0.5), v = rng.uniform(-0.5, 0.5);
      if (pick < 2.0 * axy) {
        p = Eigen::Vector3d(u * e.x(), v * e.y(), sign * 0.5 * e.z());
        n = Eigen::Vector3d(0, 0, sign);
      } else if (pick < 2.0 * (axy + axz)) {
        p = Eigen::Vector3d(u * e.x(), sign * 0.5 * e.y(), v * e.z());
        n = Eigen::Vector3d(0, sign, 0);
      } else {
        p = Eigen::Vector3d(sign * 0.5 * e.x(), u * e.y(), v * e.z());
        n = Eigen::Vector3d(sign, 0, 0);
      }
      return;
    }
    default: return;  // implicit shapes: handled above
  }
}

// Smallest root t > t_min of a t^2 + 2 b t + c = 0.
bool smallest_root(double a, double b, double c, double t_min, double& t) {
  const double disc = b * b - a * c;
  if (disc < 0.0 || a == 0.0) return false;
  const double sq = std::sqrt(disc);
  const double t0 = (-b - sq) / a, t1 = (-b + sq) / a;
  if (t0 > t_min) { t = t0; return true; }
  if (t1 > t_min) { t = t1; return true; }
  return false;
}

bool intersect_local(const Shape& s, const Eigen::Vector3d& o, const Eigen::Vector3d& d,
                     double t_min, double& t, Eigen::Vector3d& n) {
  constexpr double inf = std::numeric_limits<double>::infinity();
  if (s.type == ShapeType::mesh) return s.surface && s.surface->intersect(o, d, t_min, t, n);
  if (s.implicit()) return detail::implicit_intersect(s, o, d, t_min, t, n);
  switch (s.type) {
    case ShapeType::plane: {
      if (d.z() == 0.0) return false;
      t = -o.z() / d.z();
      if (!(t > t_min)) return false;
      const Eigen::Vector3d p = o + t * d;
      if (std::abs(p.x()) > 0.5 * s.size.x() || std::abs(p.y()) > 0.5 * s.size.y()) return false;
      n = Eigen::Vector3d::UnitZ();
      return true;
    }
    case ShapeType::sphere: {
      const double r = s.size.x();
      if (!smallest_root(d.squaredNorm(), o.dot(d), o.squaredNorm() - r * r, t_min, t)) return false;
      n = (o + t * d).normalized();
      return true;
    }
    case ShapeType::cylinder: {
      const double r = s.size.x(), hh = 0.5 * s.size.y();
      double best = inf;
      Eigen::Vector3d best_n = Eigen::Vector3d::Zero();
      // Side: solve for both roots and keep the first within the height.
      const double a = d.x() * d.x() + d.y() * d.y();
      const double b = o.x() * d.x() + o.y() * d.y();
      const double c = o.x() * o.x() + o.y() * o.y() - r * r;
      const double disc = b * b - a * c;
      if (a > 0.0 && disc >= 0.0) {
        const double sq = std::sqrt(disc);
        for (double tc : {(-b - sq) / a, (-b + sq) / a}) {
          if (tc <= t_min || tc >= best) continue;
          const Eigen::Vector3d p = o + tc * d;
          if (std::abs(p.z()) > hh) continue;
          best = tc;
          best_n = Eigen::Vector3d(p.x(), p.y(), 0.0).normalized();
        }
      }
      if (s.capped && d.z() != 0.0) {
        for (double zc : {hh, -hh}) {
          const double tc = (zc - o.z()) / d.z();
          if (tc <= t_min || tc >= best) continue;
          const Eigen::Vector3d p = o + tc * d;
          if (p.x() * p.x() + p.y() * p.y() > r * r) continue;
          best = tc;
          best_n = Eigen::Vector3d(0.0, 0.0, zc > 0 ? 1.0 : -1.0);
        }
      }
      if (best == inf) return false;
      t = best;
      n = best_n;
      return true;
    }
    case ShapeType::box: {
      const Eigen::Vector3d h = 0.5 * s.size;
      double t_near = -inf, t_far = inf;
      int axis_near = -1, axis_far = -1;
      for (int k = 0; k < 3; ++k) {
        if (d(k) == 0.0) {
          if (std::abs(o(k)) > h(k)) return false;
          continue;
        }
        double t1 = (-h(k) - o(k)) / d(k), t2 = (h(k) - o(k)) / d(k);
        if (t1 > t2) std::swap(t1, t2);
        if (t1 > t_near) { t_near = t1; axis_near = k; }
        if (t2 < t_far) { t_far = t2; axis_far = k; }
        if (t_near > t_far) return false;
      }
      int axis;
      if (t_near > t_min) { t = t_near; axis = axis_near; }
      else if (t_far > t_min) { t = t_far; axis = axis_far; }
      else return false;
      if (axis < 0) return false;
      const Eigen::Vector3d p = o + t * d;
      n = Eigen::Vector3d::Zero();
      n(axis) = p(axis) > 0.0 ? 1.0 : -1.0;
      return true;
    }
    default: return false;  // implicit shapes: handled above
  }
  return false;
}

}  // namespace

Shape Shape::plane(double sx, double sy, const Eigen::Isometry3d& pose) {
  return Shape{ShapeType::plane, Eigen::Vector3d(sx, sy, 0.0), pose, false};
}
Shape Shape::sphere(double r, const Eigen::Isometry3d& pose) {
  return Shape{ShapeType::sphere, Eigen::Vector3d(r, 0.0, 0.0), pose, false};
}
Shape Shape::cylinder(double r, double h, bool capped, const Eigen::Isometry3d& pose) {
  return Shape{ShapeType::cylinder, Eigen::Vector3d(r, h, 0.0), pose, capped};
}
Shape Shape::box(double sx, double sy, double sz, const Eigen::Isometry3d& pose) {
  return Shape{ShapeType::box, Eigen::Vector3d(sx, sy, sz), pose, false};
}

Shape Shape::rounded_box(double sx, double sy, double sz, double rounding, const Eigen::Isometry3d& pose) {
  Shape s{ShapeType::rounded_box, Eigen::Vector3d(sx, sy, sz), pose, false};
  s.rounding = rounding;
  return s;
}
Shape Shape::ellipsoid(double a, double b, double c, const Eigen::Isometry3d& pose) {
  return Shape{ShapeType::ellipsoid, Eigen::Vector3d(a, b, c), pose, false};
}
Shape Shape::mesh(std::shared_ptr<const MeshSurface> surface, const Eigen::Isometry3d& pose) {
  Shape s{ShapeType::mesh, Eigen::Vector3d::Zero(), pose, false};
  s.surface = std::move(surface);
  return s;
}
Shape Shape::revolved(std::vector<Eigen::Vector2d> profile, const Eigen::Isometry3d& pose) {
  Shape s{ShapeType::revolved, Eigen::Vector3d::Zero(), pose, false};
  s.profile = std::move(profile);
  return s;
}

double Shape::bounding_radius() const {
  switch (type) {
    case ShapeType::plane: return 0.5 * std::hypot(size.x(), size.y());
    case ShapeType::sphere: return size.x();
    case ShapeType::cylinder: return std::hypot(size.x(), size.y() / 2);
    case ShapeType::box: return (size / 2).norm();
    case ShapeType::mesh: return surface ? surface->bounding_radius() : 0.0;
    default: return detail::implicit_bounding_radius(*this);
  }
}

double signed_distance(const Shape& shape, const Eigen::Vector3d& p_world) {
  const Eigen::Vector3d p = shape.T_world_shape.inverse() * p_world;
  switch (shape.type) {
    case ShapeType::plane: {
      const Eigen::Vector2d q(std::max(std::abs(p.x()) - shape.size.x() / 2, 0.0),
                              std::max(std::abs(p.y()) - shape.size.y() / 2, 0.0));
      return std::hypot(q.norm(), p.z());
    }
    case ShapeType::sphere: return p.norm() - shape.size.x();
    case ShapeType::cylinder: {
      const double dr = std::hypot(p.x(), p.y()) - shape.size.x();
      const double dz = std::abs(p.z()) - shape.size.y() / 2;
      if (!shape.capped) return dz <= 0.0 ? std::abs(dr) : std::hypot(dr, dz);
      return std::hypot(std::max(dr, 0.0), std::max(dz, 0.0)) + std::min(std::max(dr, dz), 0.0);
    }
    case ShapeType::box: {
      const Eigen::Vector3d q = p.cwiseAbs() - shape.size / 2;
      return q.cwiseMax(0.0).norm() + std::min(q.maxCoeff(), 0.0);
    }
    case ShapeType::mesh:
      return shape.surface ? shape.surface->signed_distance(p) : std::numeric_limits<double>::quiet_NaN();
    default: return detail::implicit_distance(shape, p);
  }
}

std::vector<Eigen::Vector2d> round_profile(const std::vector<Eigen::Vector2d>& poly, double radius, int segments) {
  std::vector<Eigen::Vector2d> out;
  const std::size_t n = poly.size();
  if (n < 3 || !(radius > 0.0) || segments < 1) return poly;
  for (std::size_t i = 0; i < n; ++i) {
    const Eigen::Vector2d& prev = poly[(i + n - 1) % n];
    const Eigen::Vector2d& cur = poly[i];
    const Eigen::Vector2d& next = poly[(i + 1) % n];
    if (cur.x() <= 0.0) {  // on the axis: keep sharp
      out.push_back(cur);
      continue;
    }
    const Eigen::Vector2d a = (prev - cur).normalized();
    const Eigen::Vector2d b = (next - cur).normalized();
    const double cos_t = std::clamp(a.dot(b), -1.0, 1.0);
    const double theta = std::acos(cos_t);  // interior angle at the corner
    if (theta > constants::pi<double> - 1e-6) {
      out.push_back(cur);
      continue;
    }
    // Tangent length for a fillet of `radius`, clipped to half the shorter edge.
    double tl = radius / std::tan(theta / 2);
    const double lim = 0.5 * std::min((prev - cur).norm(), (next - cur).norm());
    const double r = tl > lim ? radius * lim / tl : radius;
    tl = std::min(tl, lim);
    const Eigen::Vector2d p0 = cur + tl * a;
    const Eigen::Vector2d p1 = cur + tl * b;
    const Eigen::Vector2d bis = (a + b).normalized();
    const Eigen::Vector2d centre = cur + bis * (r / std::sin(theta / 2));
    const double a0 = std::atan2(p0.y() - centre.y(), p0.x() - centre.x());
    double a1 = std::atan2(p1.y() - centre.y(), p1.x() - centre.x());
    double sweep = a1 - a0;
    while (sweep > constants::pi<double>) sweep -= 2 * constants::pi<double>;
    while (sweep < -constants::pi<double>) sweep += 2 * constants::pi<double>;
    for (int k = 0; k <= segments; ++k) {
      const double ang = a0 + sweep * k / segments;
      out.emplace_back(centre.x() + r * std::cos(ang), centre.y() + r * std::sin(ang));
    }
  }
  return out;
}

double Shape::area() const {
  if (implicit()) return std::numeric_limits<double>::quiet_NaN();
  switch (type) {
    case ShapeType::plane: return size.x() * size.y();
    case ShapeType::sphere: return 4.0 * constants::pi<double> * size.x() * size.x();
    case ShapeType::cylinder:
      return 2.0 * constants::pi<double> * size.x() * size.y() + (capped ? 2.0 * constants::pi<double> * size.x() * size.x() : 0.0);
    case ShapeType::box:
      return 2.0 * (size.x() * size.y() + size.x() * size.z() + size.y() * size.z());
    case ShapeType::mesh: return surface ? surface->area() : 0.0;
    default: break;
  }
  return 0.0;
}

SurfaceSample sample_surface(const Shape& shape, Index count, double noise_sigma, Rng& rng) {
  SurfaceSample out;
  count = std::max<Index>(count, 0);
  out.points.resize(3, count);
  out.normals.resize(3, count);
  const Eigen::Matrix3d R = shape.T_world_shape.linear();
  for (Index i = 0; i < count; ++i) {
    Eigen::Vector3d p = Eigen::Vector3d::Zero(), n = Eigen::Vector3d::Zero();
    sample_local(shape, rng, p, n);
    if (noise_sigma > 0.0) p += noise_sigma * rng.gaussian() * n;
    out.points.col(i) = shape.T_world_shape * p;
    out.normals.col(i) = R * n;
  }
  return out;
}

bool intersect(const Shape& shape, const Eigen::Vector3d& origin, const Eigen::Vector3d& dir,
               double t_min, double& t, Eigen::Vector3d& normal) {
  const Eigen::Isometry3d T_shape_world = shape.T_world_shape.inverse();
  const Eigen::Vector3d o = T_shape_world * origin;
  const Eigen::Vector3d d = T_shape_world.linear() * dir;
  Eigen::Vector3d n = Eigen::Vector3d::Zero();
  if (!intersect_local(shape, o, d, t_min, t, n)) return false;
  normal = shape.T_world_shape.linear() * n;
  return true;
}

}  // namespace surfgrasp::sim
