// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: 2026 surfgrasp contributors
// The parts of the Python module surfgrasp._core, one per stage group (module.cpp calls them).
#pragma once

#include <pybind11/pybind11.h>

#include "arrays.hpp"

namespace surfgrasp::python {

void bind_io(py::module_& m);        // read_cloud, write_cloud, Cloud
void bind_features(py::module_& m);  // normals, RSD, principal curvatures, descriptors, classify
void bind_fit(py::module_& m);       // the primitives and their fits
void bind_pipeline(py::module_& m);  // Pipeline, its results, IntentFilter
void bind_json(py::module_& m);      // json_line, the CLI's JSON text

/// Run `f` with a float tag or a double tag, as the points are float32 or float64.
template <class F>
decltype(auto) dispatch(const Points& p, F&& f) {
  if (p.is_double) return f(double{});
  return f(float{});
}

/// Points with the same count and dtype as `like` (a copy when the dtype differs), or a
/// ValueError naming `name`.
Points matching(const Points& like, py::handle obj, const std::string& name);

}  // namespace surfgrasp::python
