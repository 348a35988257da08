// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: 2026 surfgrasp contributors
// The primitive value types (Plane, Sphere, Cylinder, Box) and their RANSAC + LM fits.
#include <pybind11/eigen.h>

#include <optional>

#include "bindings.hpp"
#include "surfgrasp/helpers.hpp"

namespace surfgrasp::python {
namespace {

struct FitOut {
  std::string status;
  py::object model;  // Plane, Sphere, Cylinder or Box
  py::array inliers;
  double rms = 0.0;
  int iterations = 0;
};

template <class Result>
FitOut fit_out(Result&& r) {
  FitOut o;
  o.status = to_string(r.status);
  o.model = py::cast(r.model);
  o.rms = r.rms;
  o.iterations = r.iterations;
  o.inliers = array_of(std::move(r.inliers));
  return o;
}

RansacParams ransac_args(double threshold, std::uint64_t seed) {
  if (!(threshold > 0.0 && std::isfinite(threshold))) raise_value_error("threshold: must be finite and > 0");
  RansacParams r;
  r.threshold = threshold;
  r.seed = seed;
  return r;
}

// The normals a cylinder or box fit uses: the given ones, or those within 2 cm (as fit_primitive).
template <class S>
Matrix3X<S> normals_for(const Points& p, const std::optional<Points>& given) {
  if (given) return given->span<S>();
  return estimate_normals(p.span<S>(), Within{0.02}).normals;
}

FitOut plane(py::handle points, double threshold, std::uint64_t seed) {
  const Points p = points_from(points, "points");
  const RansacParams rp = ransac_args(threshold, seed);
  PlaneFit f;
  dispatch(p, [&](auto tag) {
    py::gil_scoped_release unlocked;
    f = fit_plane(p.span<decltype(tag)>(), rp);
  });
  return fit_out(std::move(f));
}

FitOut sphere(py::handle points, double threshold, std::uint64_t seed, double min_radius, double max_radius) {
  const Points p = points_from(points, "points");
  const RansacParams rp = ransac_args(threshold, seed);
  if (!(min_radius >= 0.0 && max_radius > min_radius)) raise_value_error("min_radius, max_radius: need 0 <= min < max");
  SphereFit f;
  dispatch(p, [&](auto tag) {
    py::gil_scoped_release unlocked;
    f = fit_sphere(p.span<decltype(tag)>(), rp, RadiusLimits{min_radius, max_radius});
  });
  return fit_out(std::move(f));
}

std::optional<Points> optional_normals(const Points& p, py::handle normals) {
  if (normals.is_none()) return std::nullopt;
  return matching(p, normals, "normals");
}

FitOut cylinder(py::handle points, py::handle normals, double threshold, std::uint64_t seed) {
  const Points p = points_from(points, "points");
  const std::optional<Points> n = optional_normals(p, normals);
  const RansacParams rp = ransac_args(threshold, seed);
  CylinderFit f;
  dispatch(p, [&](auto tag) {
    using S = decltype(tag);
    py::gil_scoped_release unlocked;
    const Matrix3X<S> nn = normals_for<S>(p, n);
    f = fit_cylinder(p.span<S>(), make_point_span(nn), rp);
  });
  return fit_out(std::move(f));
}

FitOut box(py::handle points, const Plane& support, py::handle normals) {
  const Points p = points_from(points, "points");
  const std::optional<Points> n = optional_normals(p, normals);
  if (!support.normal.allFinite() || std::abs(support.normal.norm() - 1.0) > 1e-6 || !std::isfinite(support.d))
    raise_value_error("support: the plane's normal must be a finite unit vector and d finite");
  BoxFit f;
  dispatch(p, [&](auto tag) {
    using S = decltype(tag);
    py::gil_scoped_release unlocked;
    const Matrix3X<S> nn = normals_for<S>(p, n);
    f = fit_box(p.span<S>(), make_point_span(nn), support);
  });
  return fit_out(std::move(f));
}

void bind_primitives(py::module_& m) {
  py::class_<Plane>(m, "Plane", "n . p + d = 0 with |n| = 1.")
      .def(py::init([](const Eigen::Vector3d& normal, double d) { return Plane{normal, d}; }), py::arg("normal"), py::arg("d"))
      .def_readwrite("normal", &Plane::normal)
      .def_readwrite("d", &Plane::d)
      .def("__repr__", [](const Plane& p) {
        return "Plane(normal=(" + std::to_string(p.normal.x()) + ", " + std::to_string(p.normal.y()) + ", " +
               std::to_string(p.normal.z()) + "), d=" + std::to_string(p.d) + ")";
      });
  py::class_<Sphere>(m, "Sphere")
      .def(py::init([](const Eigen::Vector3d& c, double r) { return Sphere{c, r}; }), py::arg("center"), py::arg("radius"))
      .def_readwrite("center", &Sphere::center)
      .def_readwrite("radius", &Sphere::radius);
  py::class_<Cylinder>(m, "Cylinder", "A point on the axis, the unit axis, the radius; center and height bound its extent.")
      .def(py::init([](const Eigen::Vector3d& point, const Eigen::Vector3d& axis, double r, const Eigen::Vector3d& center,
                       double height) { return Cylinder{point, axis, r, center, height}; }),
           py::arg("point"), py::arg("axis"), py::arg("radius"), py::arg("center"), py::arg("height"))
      .def_readwrite("point", &Cylinder::point)
      .def_readwrite("axis", &Cylinder::axis)
      .def_readwrite("radius", &Cylinder::radius)
      .def_readwrite("center", &Cylinder::center)
      .def_readwrite("height", &Cylinder::height);
  py::class_<Box>(m, "Box", "Center, axes (columns, a rotation) and full extents along them (m).")
      .def(py::init([](const Eigen::Vector3d& c, const Eigen::Matrix3d& axes, const Eigen::Vector3d& e) { return Box{c, axes, e}; }),
           py::arg("center"), py::arg("axes"), py::arg("extents"))
      .def_readwrite("center", &Box::center)
      .def_readwrite("axes", &Box::axes)
      .def_readwrite("extents", &Box::extents);
}

}  // namespace

void bind_fit(py::module_& m) {
  bind_primitives(m);
  py::class_<FitOut>(m, "Fit", "A fitted primitive: status, model, inlier indices, RMS (m) and RANSAC hypotheses drawn.")
      .def_readonly("status", &FitOut::status)
      .def_readonly("model", &FitOut::model)
      .def_readonly("inliers", &FitOut::inliers)
      .def_readonly("rms", &FitOut::rms)
      .def_readonly("iterations", &FitOut::iterations);
  m.def("fit_plane", &plane, py::arg("points"), py::kw_only(), py::arg("threshold") = 0.01, py::arg("seed") = 1,
        "RANSAC + least-squares plane.");
  m.def("fit_sphere", &sphere, py::arg("points"), py::kw_only(), py::arg("threshold") = 0.01, py::arg("seed") = 1,
        py::arg("min_radius") = 1e-4, py::arg("max_radius") = 1e3, "RANSAC + Levenberg-Marquardt sphere.");
  m.def("fit_cylinder", &cylinder, py::arg("points"), py::arg("normals") = py::none(), py::kw_only(),
        py::arg("threshold") = 0.01, py::arg("seed") = 1,
        "RANSAC + Levenberg-Marquardt cylinder (normals within 2 cm when none are given).");
  m.def("fit_box", &box, py::arg("points"), py::arg("support"), py::arg("normals") = py::none(),
        "A box standing on the support plane (normal up, towards the box).");
}

}  // namespace surfgrasp::python
