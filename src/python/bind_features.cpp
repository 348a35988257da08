// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: 2026 surfgrasp contributors
// Normals, RSD, principal curvatures, the descriptors and the classifier: the C++ helpers
// (surfgrasp/helpers.hpp) on numpy arrays.
#include <pybind11/stl.h>

#include <cmath>
#include <optional>

#include "bindings.hpp"
#include "surfgrasp/core/units.hpp"
#include "surfgrasp/helpers.hpp"

namespace surfgrasp::python {

Points matching(const Points& like, py::handle obj, const std::string& name) {
  Points p = points_from(obj, name);
  if (p.count != like.count)
    raise_value_error(name + ": " + std::to_string(p.count) + " rows for " + std::to_string(like.count) + " points");
  if (p.is_double != like.is_double) {
    py::dtype to = like.is_double ? py::dtype::of<double>() : py::dtype::of<float>();
    p = points_from(p.array.attr("astype")(to), name);
    p.in_place = false;
  }
  return p;
}

namespace {

struct NormalsOut {
  py::array normals, curvature, point_status;
  std::string status;
  Index valid = 0;
};
struct RsdOut {
  py::array r_min, r_max, point_status;
  std::string status;
  Index valid = 0;
};
struct CurvaturesOut {
  py::array pc1, pc2, k1, k2, direction, point_status;
  std::string status;
  Index valid = 0;
};
struct DescriptorOut {
  std::string kind, status;
  py::array bins;
  Index voxels = 0;
};
struct ClassificationOut {
  py::object cls;  // str, or None when the cluster could not be described
  py::array scores;
  std::string status;
  Index voxels = 0;  // of the descriptor the class was drawn from
};
struct UnitsOut {
  std::string status, likely;
  double median_range = 0.0;
};

double radius_arg(double r, const char* name) {
  if (!(r > 0.0 && std::isfinite(r))) raise_value_error(std::string(name) + ": must be finite and > 0, got " + std::to_string(r));
  return r;
}

DescriptorKind kind_arg(const std::string& s) {
  DescriptorKind k;
  if (!parse_descriptor_kind(s, k)) raise_value_error("descriptor: expected 'grsd' or 'gpcsd', got '" + s + "'");
  return k;
}

template <class Scalar>
NormalsOut normals_out(Normals<Scalar>&& n) {
  NormalsOut o;
  o.status = to_string(n.status);
  o.valid = n.valid;
  o.normals = rows_of(std::move(n.normals));
  o.curvature = array_of(std::move(n.curvature));
  o.point_status = status_codes(std::move(n.point_status));
  return o;
}

NormalsOut normals(py::handle points, std::optional<Index> k, std::optional<double> radius, py::handle viewpoint) {
  const Points p = points_from(points, "points");
  if (k && radius) raise_value_error("estimate_normals: give k or radius, not both");
  if (k && *k < 1) raise_value_error("k: must be >= 1, got " + std::to_string(*k));
  if (radius) radius_arg(*radius, "radius");
  const Eigen::Vector3d vp = vector3_from(viewpoint, "viewpoint");
  return dispatch(p, [&](auto tag) {
    using S = decltype(tag);
    Normals<S> n;
    {
      py::gil_scoped_release unlocked;
      const Vector3<S> v = vp.cast<S>();
      n = radius ? estimate_normals(p.span<S>(), Within{*radius}, v) : estimate_normals(p.span<S>(), Knn{k.value_or(30)}, v);
    }
    return normals_out(std::move(n));
  });
}

RsdMethod method_arg(const std::string& s) {
  if (s == "exact") return RsdMethod::exact;
  if (s == "pcl") return RsdMethod::pcl;
  raise_value_error("method: expected 'exact' or 'pcl', got '" + s + "'");
}

RsdOut rsd(py::handle points, py::handle normals_in, double radius, const std::string& method) {
  const Points p = points_from(points, "points");
  const Points n = matching(p, normals_in, "normals");
  radius_arg(radius, "radius");
  const RsdMethod m = method_arg(method);
  return dispatch(p, [&](auto tag) {
    using S = decltype(tag);
    Rsd<S> r;
    {
      py::gil_scoped_release unlocked;
      r = estimate_rsd(p.span<S>(), n.span<S>(), Within{radius}, m);
    }
    RsdOut o;
    o.status = to_string(r.status);
    o.valid = r.valid;
    o.r_min = array_of(std::move(r.r_min));
    o.r_max = array_of(std::move(r.r_max));
    o.point_status = status_codes(std::move(r.point_status));
    return o;
  });
}

CurvaturesOut curvatures(py::handle points, py::handle normals_in, double radius) {
  const Points p = points_from(points, "points");
  const Points n = matching(p, normals_in, "normals");
  radius_arg(radius, "radius");
  return dispatch(p, [&](auto tag) {
    using S = decltype(tag);
    PrincipalCurvatures<S> c;
    {
      py::gil_scoped_release unlocked;
      c = estimate_principal_curvatures(p.span<S>(), n.span<S>(), Within{radius});
    }
    CurvaturesOut o;
    o.status = to_string(c.status);
    o.valid = c.valid;
    o.pc1 = array_of(std::move(c.pc1));
    o.pc2 = array_of(std::move(c.pc2));
    o.k1 = array_of(std::move(c.k1));
    o.k2 = array_of(std::move(c.k2));
    o.direction = rows_of(std::move(c.direction));
    o.point_status = status_codes(std::move(c.point_status));
    return o;
  });
}

DescriptorOut describe(py::handle points, const std::string& descriptor, py::handle viewpoint) {
  const Points p = points_from(points, "points");
  const DescriptorKind kind = kind_arg(descriptor);
  const Eigen::Vector3d vp = vector3_from(viewpoint, "viewpoint");
  Descriptor d;
  Status st = Status::ok;
  dispatch(p, [&](auto tag) {
    using S = decltype(tag);
    py::gil_scoped_release unlocked;
    ClusterDescriber<S> describer;
    st = describer.describe(p.span<S>(), DescriptorSettings{}, kind, d, vp.cast<S>());
  });
  DescriptorOut o;
  o.kind = to_string(kind);
  o.status = to_string(st);
  o.voxels = d.voxels;
  o.bins = array_of(std::vector<float>(d.bins.begin(), d.bins.begin() + d.size()));
  return o;
}

ClassificationOut classify_points(py::handle points, const std::string& descriptor, py::handle viewpoint) {
  const Points p = points_from(points, "points");
  const DescriptorKind kind = kind_arg(descriptor);
  const Eigen::Vector3d vp = vector3_from(viewpoint, "viewpoint");
  // classify_cluster's steps, keeping the descriptor's voxel count (the CLI prints it).
  const MlpModel& model = builtin_model(kind);
  Descriptor d;
  Classification c;
  dispatch(p, [&](auto tag) {
    using S = decltype(tag);
    py::gil_scoped_release unlocked;
    ClusterDescriber<S> describer;
    c.status = describer.describe(p.span<S>(), model.settings, model.descriptor, d, Vector3<S>(vp.cast<S>()));
    if (c.status == Status::ok) c = classify(model, d);
    else c.scores.fill(constants::nan<float>);
  });
  ClassificationOut o;
  o.voxels = d.voxels;
  o.status = to_string(c.status);
  o.cls = c.status == Status::ok ? py::object(py::str(to_string(c.cls))) : py::none();
  o.scores = array_of(std::vector<float>(c.scores.begin(), c.scores.end()));
  return o;
}

UnitsOut units(py::handle points) {
  const Points p = points_from(points, "points");
  UnitsCheck u;
  dispatch(p, [&](auto tag) { u = detect_units(p.span<decltype(tag)>()); });
  return {to_string(u.status), to_string(u.likely), u.median_range};
}

Index valid_points(py::handle points) {
  const Points p = points_from(points, "points");
  return dispatch(p, [&](auto tag) {
    const auto span = p.span<decltype(tag)>();
    Index n = 0;
    for (Index i = 0; i < span.cols(); ++i) n += is_valid_point(span.col(i));
    return n;
  });
}

py::dict settings_of(const DescriptorSettings& s) {
  py::dict d;
  d["voxel"] = s.voxel;
  d["radius"] = s.radius;
  d["normals_radius"] = s.normals_radius;
  d["rsd_method"] = s.rsd_method == RsdMethod::pcl ? "pcl" : "exact";
  return d;
}

}  // namespace

void bind_features(py::module_& m) {
  py::class_<NormalsOut>(m, "Normals", "Unit normals (N, 3) facing the viewpoint, and curvature (N,); NaN where undefined.")
      .def_readonly("normals", &NormalsOut::normals)
      .def_readonly("curvature", &NormalsOut::curvature)
      .def_readonly("point_status", &NormalsOut::point_status, "uint8 per point: 0 ok, 1 invalid_point, 2 too_few_neighbors, 3 degenerate")
      .def_readonly("valid", &NormalsOut::valid)
      .def_readonly("status", &NormalsOut::status);
  py::class_<RsdOut>(m, "Rsd", "RSD radii r_min and r_max (m) per point; NaN where undefined.")
      .def_readonly("r_min", &RsdOut::r_min)
      .def_readonly("r_max", &RsdOut::r_max)
      .def_readonly("point_status", &RsdOut::point_status)
      .def_readonly("valid", &RsdOut::valid)
      .def_readonly("status", &RsdOut::status);
  py::class_<CurvaturesOut>(m, "Curvatures", "Principal curvatures per point: PCL's pc1 >= pc2, k1, k2 (1/m), the direction.")
      .def_readonly("pc1", &CurvaturesOut::pc1)
      .def_readonly("pc2", &CurvaturesOut::pc2)
      .def_readonly("k1", &CurvaturesOut::k1)
      .def_readonly("k2", &CurvaturesOut::k2)
      .def_readonly("direction", &CurvaturesOut::direction)
      .def_readonly("point_status", &CurvaturesOut::point_status)
      .def_readonly("valid", &CurvaturesOut::valid)
      .def_readonly("status", &CurvaturesOut::status);
  py::class_<DescriptorOut>(m, "Descriptor", "A cluster's GRSD (21 bins) or GPCSD (24 bins) histogram.")
      .def_readonly("kind", &DescriptorOut::kind)
      .def_readonly("bins", &DescriptorOut::bins)
      .def_readonly("voxels", &DescriptorOut::voxels)
      .def_property_readonly("settings", [](const DescriptorOut&) { return settings_of(DescriptorSettings{}); },
                             "voxel, radius, normals_radius (m) and rsd_method it was computed with")
      .def_readonly("status", &DescriptorOut::status);
  py::class_<ClassificationOut>(m, "Classification", "The MLP's class of a cluster and its scores (box, cylinder, sphere).")
      .def_readonly("cls", &ClassificationOut::cls)
      .def_readonly("scores", &ClassificationOut::scores)
      .def_readonly("voxels", &ClassificationOut::voxels)
      .def_readonly("status", &ClassificationOut::status);
  py::class_<UnitsOut>(m, "UnitsCheck", "Whether a cloud is plausibly in metres (core/units.hpp).")
      .def_readonly("status", &UnitsOut::status, "ok: metres; invalid_argument: clearly not; empty_input")
      .def_readonly("likely", &UnitsOut::likely, "metres, centimetres or millimetres")
      .def_readonly("median_range", &UnitsOut::median_range, "of the valid points from the origin, in the cloud's units")
      .def_property_readonly_static("max_median_range", [](py::object) { return kMaxMedianRangeMetres; });

  const py::tuple origin = py::make_tuple(0.0, 0.0, 0.0);
  m.def("estimate_normals", &normals, py::arg("points"), py::kw_only(), py::arg("k") = py::none(),
        py::arg("radius") = py::none(), py::arg("viewpoint") = origin,
        "Normals and curvature from the k nearest neighbours (k=30 when neither is given) or those within radius (m).");
  m.def("estimate_rsd", &rsd, py::arg("points"), py::arg("normals"), py::kw_only(), py::arg("radius") = 0.02,
        py::arg("method") = "exact", "RSD radii from the neighbours within radius (m): method 'exact' or 'pcl'.");
  m.def("principal_curvatures", &curvatures, py::arg("points"), py::arg("normals"), py::kw_only(),
        py::arg("radius") = 0.02, "Principal curvatures from the neighbours within radius (m).");
  m.def("describe", &describe, py::arg("points"), py::kw_only(), py::arg("descriptor") = "grsd",
        py::arg("viewpoint") = origin, "The GRSD or GPCSD of one object's points (the CLI's describe).");
  m.def("check_units", &units, py::arg("points"), "Whether the points are plausibly in metres, and else their likely unit.");
  m.def("valid_points", &valid_points, py::arg("points"), "How many points are measured: finite and not (0, 0, 0).");
  m.def("classify", &classify_points, py::arg("points"), py::kw_only(), py::arg("descriptor") = "grsd",
        py::arg("viewpoint") = origin, "Box, cylinder or sphere of one object's points, with the built-in model.");
}

}  // namespace surfgrasp::python
