// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: 2026 surfgrasp contributors
// numpy in and out for the Python module: points are viewed in place where their layout allows,
// results move into numpy arrays without a copy (docs/python.md, "Copies").
#pragma once

#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>

#include <string>
#include <utility>
#include <vector>

#include "surfgrasp/core/point_span.hpp"
#include "surfgrasp/core/types.hpp"

namespace surfgrasp::python {

namespace py = pybind11;

/// An (N, 3) or (H, W, 3) array of float32 or float64 points, held (so that its buffer outlives
/// the span) and viewed as a PointSpan. `in_place` is false when a copy had to be made: another
/// dtype than float32/float64 is refused, but a layout a span cannot view (a column-major array,
/// negative strides, x, y, z not adjacent, rows not evenly spaced) is copied to C order.
struct Points {
  py::array array;
  bool is_double = false;
  const void* data = nullptr;
  Index count = 0;
  Index stride = 3;  ///< scalars from one point to the next
  Index width = 0;   ///< (H, W, 3): W and H; (N, 3): 0 and 0
  Index height = 0;
  bool in_place = true;

  template <class Scalar>
  PointSpan<Scalar> span() const {
    return make_point_span(static_cast<const Scalar*>(data), count, stride);
  }
};

/// The points of `obj` (a numpy array or anything numpy.asarray takes, which is then a copy),
/// or a ValueError that starts with `name` and gives the reason.
Points points_from(py::handle obj, const std::string& name);

/// A ValueError with `message`; file names in it may be any bytes (decoded as the file system's).
[[noreturn]] void raise_value_error(const std::string& message);

/// Move `owner` to the heap and return an array of `shape` over `data` (inside it), kept alive
/// by a capsule that deletes it: no copy.
template <class T, class Owner>
py::array adopt(Owner&& owner, const T* (*data)(const std::decay_t<Owner>&), std::vector<py::ssize_t> shape) {
  using Held = std::decay_t<Owner>;
  auto* held = new Held(std::forward<Owner>(owner));
  py::capsule base(held, [](void* p) { delete static_cast<Held*>(p); });
  return py::array_t<T>(std::move(shape), data(*held), base);
}

/// A 3xN matrix as an (N, 3) array, without a copy (the matrix's columns are the rows).
template <class Scalar>
py::array rows_of(Matrix3X<Scalar>&& m) {
  const auto n = static_cast<py::ssize_t>(m.cols());
  return adopt<Scalar>(std::move(m), +[](const Matrix3X<Scalar>& x) { return x.data(); }, {n, 3});
}

/// A vector as a 1-D array, without a copy.
template <class Scalar>
py::array array_of(VectorX<Scalar>&& v) {
  const auto n = static_cast<py::ssize_t>(v.size());
  return adopt<Scalar>(std::move(v), +[](const VectorX<Scalar>& x) { return x.data(); }, {n});
}

template <class T>
py::array array_of(std::vector<T>&& v) {
  const auto n = static_cast<py::ssize_t>(v.size());
  return adopt<T>(std::move(v), +[](const std::vector<T>& x) { return x.data(); }, {n});
}

/// Per-point statuses as uint8 codes (0 ok, 1 invalid_point, 2 too_few_neighbors, 3 degenerate).
py::array status_codes(std::vector<PointStatus>&& s);

/// A length-3 vector argument (a viewpoint, an axis), or a ValueError naming `name`.
Eigen::Vector3d vector3_from(py::handle obj, const std::string& name);

}  // namespace surfgrasp::python
