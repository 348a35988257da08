// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: 2026 surfgrasp contributors
// surfgrasp._core: the compiled half of the Python package (python/surfgrasp/__init__.py is the
// other). docs/python.md is its guide.
#include "bindings.hpp"
#include "surfgrasp/scene_ply.hpp"
#include "surfgrasp/version.hpp"

namespace surfgrasp::python {
namespace {

// What every function sees of `points`: an array over the very buffer it reads (the input's own
// when it was viewed in place), so that a test can tell a view from a copy.
py::tuple points_view(py::handle points) {
  const Points p = points_from(points, "points");
  const py::ssize_t item = p.is_double ? 8 : 4;
  const py::dtype dt = p.is_double ? py::dtype::of<double>() : py::dtype::of<float>();
  py::array view(dt, {static_cast<py::ssize_t>(p.count), py::ssize_t(3)}, {item * p.stride, item}, p.data, p.array);
  return py::make_tuple(view, p.in_place);
}

}  // namespace
}  // namespace surfgrasp::python

PYBIND11_MODULE(_core, m) {
  using namespace surfgrasp::python;
  m.doc() = "surfgrasp: surface geometry of point clouds for grasping (the compiled module)";
  m.attr("__version__") = SURFGRASP_VERSION_STRING;
  m.attr("CLASSES") = py::make_tuple("box", "cylinder", "sphere");
  py::dict colours;  // the scene file's (scene_ply.hpp)
  const auto rgb = [](surfgrasp::Rgb8 c) { return py::make_tuple(c.r, c.g, c.b); };
  namespace sc = surfgrasp::scene_colours;
  colours["table"] = rgb(sc::table);
  colours["faded"] = rgb(sc::faded);
  colours["plane_patch"] = rgb(sc::plane_patch);
  colours["unclassified"] = rgb(sc::unclassified);
  colours["selected_gripper"] = rgb(sc::selected_gripper);
  colours["other_gripper"] = rgb(sc::other_gripper);
  for (int k = 0; k < surfgrasp::kPrimitiveClassCount; ++k) {
    const auto c = static_cast<surfgrasp::PrimitiveClass>(k);
    colours[surfgrasp::to_string(c)] = rgb(surfgrasp::class_colour(c));
    colours[(std::string(surfgrasp::to_string(c)) + "_points").c_str()] = rgb(surfgrasp::class_point_colour(c));
  }
  m.attr("SCENE_COLOURS") = colours;
  bind_io(m);
  bind_features(m);
  bind_fit(m);
  bind_pipeline(m);
  bind_json(m);
  m.def("points_view", &points_view, py::arg("points"),
        "(view, in_place): the (N, 3) points every function reads, and whether they are the input's own "
        "buffer (False: a copy was made).");
}
