// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: 2026 surfgrasp contributors
#include "arrays.hpp"

#include <cmath>
#include <limits>
#include <sstream>

namespace surfgrasp::python {

void raise_value_error(const std::string& message) {
  // The message may hold a file name that is not UTF-8: decode it as the file system's names are
  // (surrogateescape), as os.fsdecode does, so that the error itself never fails.
  PyObject* text = PyUnicode_DecodeFSDefaultAndSize(message.data(), static_cast<Py_ssize_t>(message.size()));
  if (text == nullptr) throw py::error_already_set();
  PyErr_SetObject(PyExc_ValueError, text);
  Py_DECREF(text);
  throw py::error_already_set();
}

namespace {

std::string shape_of(const py::array& a) {
  std::ostringstream s;
  s << '(';
  for (py::ssize_t d = 0; d < a.ndim(); ++d) s << (d ? ", " : "") << a.shape(d);
  s << (a.ndim() == 1 ? ",)" : ")");
  return s.str();
}

// The distance in scalars between consecutive points when a PointSpan can view `a` (float of
// `item` bytes, shape checked): x, y, z adjacent, points evenly spaced at least 3 scalars apart,
// and (H, W, 3) rows W points apart. 0 when it cannot.
py::ssize_t span_stride(const py::array& a, py::ssize_t item) {
  const py::ssize_t nd = a.ndim();
  if (a.strides(nd - 1) != item) return 0;
  const py::ssize_t rows = nd == 3 ? a.shape(0) : 1, cols = a.shape(nd - 2);
  if (rows * cols <= 1) return 3;
  const py::ssize_t point = cols > 1 ? a.strides(nd - 2) : a.strides(0);  // (H, 1, 3): down the rows
  if (point % item != 0 || point < 3 * item) return 0;
  if (rows > 1 && cols > 1 && a.strides(0) != point * cols) return 0;
  return point / item;
}

}  // namespace

Points points_from(py::handle obj, const std::string& name) {
  Points p;
  if (py::isinstance<py::array>(obj)) {
    p.array = py::reinterpret_borrow<py::array>(obj);
  } else {
    p.array = py::array::ensure(obj);
    if (!p.array) {
      PyErr_Clear();
      raise_value_error(name + ": expected an array of points, got " + std::string(py::str(py::type::of(obj).attr("__name__"))));
    }
    p.in_place = false;
  }
  const py::dtype dt = p.array.dtype();
  if (dt.is(py::dtype::of<float>())) {
    p.is_double = false;
  } else if (dt.is(py::dtype::of<double>())) {
    p.is_double = true;
  } else {
    raise_value_error(name + ": points must be float32 or float64, got " + std::string(py::str(py::handle(dt))));
  }
  const py::ssize_t nd = p.array.ndim();
  if (!((nd == 2 || nd == 3) && p.array.shape(nd - 1) == 3))
    raise_value_error(name + ": points must be an (N, 3) or (H, W, 3) array, got shape " + shape_of(p.array));
  const py::ssize_t count = nd == 2 ? p.array.shape(0) : p.array.shape(0) * p.array.shape(1);
  if (count > static_cast<py::ssize_t>(std::numeric_limits<Index>::max()))
    raise_value_error(name + ": " + std::to_string(count) + " points are more than a cloud holds");
  const py::ssize_t item = p.array.itemsize();
  py::ssize_t stride = span_stride(p.array, item);
  if (stride == 0) {
    p.array = p.is_double ? py::array(py::array_t<double, py::array::c_style | py::array::forcecast>::ensure(p.array))
                          : py::array(py::array_t<float, py::array::c_style | py::array::forcecast>::ensure(p.array));
    p.in_place = false;
    stride = 3;
  }
  p.data = p.array.data();
  p.count = static_cast<Index>(count);
  p.stride = static_cast<Index>(stride);
  if (nd == 3) {
    p.height = static_cast<Index>(p.array.shape(0));
    p.width = static_cast<Index>(p.array.shape(1));
  }
  return p;
}

py::array status_codes(std::vector<PointStatus>&& s) {
  static_assert(sizeof(PointStatus) == 1, "PointStatus is one byte");
  const auto n = static_cast<py::ssize_t>(s.size());
  return adopt<std::uint8_t>(std::move(s), +[](const std::vector<PointStatus>& x) {
    return reinterpret_cast<const std::uint8_t*>(x.data());
  }, {n});
}

Eigen::Vector3d vector3_from(py::handle obj, const std::string& name) {
  py::array_t<double, py::array::c_style | py::array::forcecast> a;
  try {
    a = py::array_t<double, py::array::c_style | py::array::forcecast>::ensure(obj);
  } catch (const py::error_already_set&) {
  }
  if (!a || a.size() != 3 || a.ndim() != 1) {
    PyErr_Clear();
    raise_value_error(name + ": expected 3 numbers");
  }
  const Eigen::Vector3d v(a.at(0), a.at(1), a.at(2));
  if (!v.allFinite()) raise_value_error(name + ": not finite");
  return v;
}

}  // namespace surfgrasp::python
