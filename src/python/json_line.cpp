// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: 2026 surfgrasp contributors
// json_line(obj): a Python value as the command line prints JSON (nlohmann's dump, keys sorted, bad
// UTF-8 replaced), so that surfgrasp.batch prints the CLI's very bytes: Python's float repr and
// nlohmann's may pick different shortest digits for the same double (0.9998550415039062 / ...063).
#include <nlohmann/json.hpp>

#include <cmath>

#include "bindings.hpp"

namespace surfgrasp::python {
namespace {

nlohmann::json to_json(py::handle x, int depth) {
  if (depth > 64) raise_value_error("json_line: nested too deeply");
  if (x.is_none()) return nullptr;
  if (py::isinstance<py::bool_>(x)) return x.cast<bool>();
  if (py::isinstance<py::int_>(x)) return x.cast<std::int64_t>();
  if (py::isinstance<py::float_>(x)) {
    const double v = x.cast<double>();
    return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(nullptr);  // the CLI prints NaN as null
  }
  if (py::isinstance<py::str>(x)) {  // as the file system's bytes: a non-UTF-8 name keeps its bytes
    const py::bytes b = py::module_::import("os").attr("fsencode")(x);
    return std::string(b);
  }
  if (py::isinstance<py::dict>(x)) {
    nlohmann::json j = nlohmann::json::object();
    for (const auto& kv : x.cast<py::dict>()) j[py::str(kv.first).cast<std::string>()] = to_json(kv.second, depth + 1);
    return j;
  }
  if (py::isinstance<py::list>(x) || py::isinstance<py::tuple>(x)) {
    nlohmann::json j = nlohmann::json::array();
    for (const py::handle v : x) j.push_back(to_json(v, depth + 1));
    return j;
  }
  raise_value_error("json_line: cannot write a " + std::string(py::str(py::type::of(x).attr("__name__"))));
}

}  // namespace

void bind_json(py::module_& m) {
  m.def("json_line", [](py::handle obj) {
    const std::string text = to_json(obj, 0).dump(-1, ' ', false, nlohmann::json::error_handler_t::replace);
    return py::str(text);  // valid UTF-8: bad bytes were replaced
  }, py::arg("obj"), "obj as one line of JSON, byte for byte as the surfgrasp command line prints it.");
}

}  // namespace surfgrasp::python
