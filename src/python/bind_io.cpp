// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: 2026 surfgrasp contributors
// read_cloud, write_cloud and the Cloud they pass.
#include <cerrno>
#include <filesystem>
#include <memory>

#include "arrays.hpp"
#include "bindings.hpp"
#include "surfgrasp/io/cloud.hpp"
#include "surfgrasp/io/pcd.hpp"

namespace surfgrasp::python {
namespace {

// A path as the file system's bytes (str, bytes or os.PathLike: os.fsencode), so that a name that
// is not UTF-8 reaches the reader as it is.
std::string path_bytes(py::handle path) {
  const py::bytes b = py::module_::import("os").attr("fsencode")(path);
  return std::string(b);
}

// The offset of x when x, y and z are adjacent fields of one float type, one component each: the
// layout .xyz views in place. -1 otherwise.
int adjacent_xyz(const io::Cloud& c, char& type, int& size) {
  const int x = c.field_index("x");
  if (x < 0 || x + 2 >= static_cast<int>(c.fields.size())) return -1;
  const io::Field& fx = c.fields[static_cast<std::size_t>(x)];
  if (fx.type != 'F' || (fx.size != 4 && fx.size != 8)) return -1;
  const char* names[] = {"x", "y", "z"};
  for (int k = 0; k < 3; ++k) {
    const io::Field& f = c.fields[static_cast<std::size_t>(x + k)];
    if (f.name != names[k] || f.type != 'F' || f.size != fx.size || f.count != 1) return -1;
  }
  type = fx.type;
  size = fx.size;
  return static_cast<int>(c.field_offset(x));
}

// The points of `c` as an (N, 3) array: a view of its records where x, y, z are adjacent float
// fields (writable: write_cloud saves what it holds), else a float32 copy.
py::array xyz_of(py::object self) {
  auto& c = self.cast<io::Cloud&>();
  char type = 0;
  int size = 0;
  const int offset = adjacent_xyz(c, type, size);
  if (offset < 0 || c.size() == 0) return rows_of(c.xyz<float>());
  const auto n = static_cast<py::ssize_t>(c.size());
  const auto record = static_cast<py::ssize_t>(c.point_size());
  std::uint8_t* first = c.data.data() + offset;
  if (record % size != 0) return rows_of(c.xyz<float>());  // not a whole number of floats apart
  if (size == 4) return py::array_t<float>({n, py::ssize_t(3)}, {record, py::ssize_t(4)}, reinterpret_cast<float*>(first), self);
  return py::array_t<double>({n, py::ssize_t(3)}, {record, py::ssize_t(8)}, reinterpret_cast<double*>(first), self);
}

io::Cloud read(py::handle path) {
  const std::string p = path_bytes(path);
  io::Cloud c;
  io::IoResult r;
  {
    py::gil_scoped_release unlocked;
    r = io::read_cloud(p, c);
  }
  std::error_code ec;
  if (!r && !std::filesystem::exists(p, ec)) {
    // FileNotFoundError(errno, the reader's message, the path): strerror is the CLI's message.
    py::object message = py::reinterpret_steal<py::object>(
        PyUnicode_DecodeFSDefaultAndSize(r.message.data(), static_cast<Py_ssize_t>(r.message.size())));
    py::object err = py::module_::import("builtins").attr("FileNotFoundError")(ENOENT, message, path);
    PyErr_SetObject(PyExc_FileNotFoundError, err.ptr());
    throw py::error_already_set();
  }
  if (!r) raise_value_error(r.message);
  if (!c.has_xyz()) raise_value_error(p + ": the cloud has no x, y, z fields");
  return c;
}

void write(py::handle path, py::handle what, const std::string& encoding, Index width, Index height) {
  io::Encoding enc;
  if (encoding == "ascii") enc = io::Encoding::ascii;
  else if (encoding == "binary") enc = io::Encoding::binary;
  else if (encoding == "binary_compressed") enc = io::Encoding::binary_compressed;
  else raise_value_error("encoding: expected ascii, binary or binary_compressed, got '" + encoding + "'");
  const std::string p = path_bytes(path);
  io::Cloud made;
  const io::Cloud* cloud = nullptr;
  if (py::isinstance<io::Cloud>(what)) {
    cloud = &what.cast<const io::Cloud&>();
  } else {
    const Points pts = points_from(what, "write_cloud");
    if (width == 0 && pts.width > 0) {
      width = pts.width;
      height = pts.height;
    }
    if (width < 0 || height < 0 || (width > 0 && static_cast<std::int64_t>(width) * std::max<Index>(height, 1) != pts.count))
      raise_value_error("write_cloud: width x height does not hold the " + std::to_string(pts.count) + " points");
    const auto w = static_cast<std::uint32_t>(width), h = static_cast<std::uint32_t>(std::max<Index>(height, 1));
    made = pts.is_double ? io::make_cloud(pts.span<double>(), w, h) : io::make_cloud(pts.span<float>(), w, h);
    cloud = &made;
  }
  io::IoResult r;
  {
    py::gil_scoped_release unlocked;
    r = io::write_pcd(p, *cloud, enc);
  }
  if (!r) raise_value_error(r.message);
}

}  // namespace

void bind_io(py::module_& m) {
  py::class_<io::Cloud>(m, "Cloud", "A point cloud read from a PCD or PLY file: its records, width and height.")
      .def_property_readonly("xyz", &xyz_of,
                             "(N, 3) points: a view of the records (no copy) where x, y, z are adjacent float fields, "
                             "else a float32 copy. NaN (or (0, 0, 0)) where a pixel has no return.")
      .def_property_readonly("width", [](const io::Cloud& c) { return c.width; })
      .def_property_readonly("height", [](const io::Cloud& c) { return c.height; })
      .def_property_readonly("organized", &io::Cloud::organized)
      .def_property_readonly("fields", [](const io::Cloud& c) {
        py::list names;
        for (const io::Field& f : c.fields) names.append(f.name);
        return names;
      })
      .def_property_readonly("viewpoint", [](const io::Cloud& c) { return py::make_tuple(c.viewpoint[0], c.viewpoint[1],
          c.viewpoint[2], c.viewpoint[3], c.viewpoint[4], c.viewpoint[5], c.viewpoint[6]); },
                             "The sensor's pose: tx, ty, tz, qw, qx, qy, qz.")
      .def("field", [](const io::Cloud& c, const std::string& name) {
             const int k = c.field_index(name);
             if (k < 0) raise_value_error("field: the cloud has no field '" + name + "'");
             const int count = c.fields[static_cast<std::size_t>(k)].count;
             std::vector<double> all(c.size() * static_cast<std::size_t>(count));
             for (int j = 0; j < count; ++j) {
               const std::vector<double> v = c.values(name, j);
               for (std::size_t i = 0; i < v.size(); ++i) all[i * static_cast<std::size_t>(count) + static_cast<std::size_t>(j)] = v[i];
             }
             py::array a = array_of(std::move(all));
             return count == 1 ? a : a.reshape({static_cast<py::ssize_t>(c.size()), static_cast<py::ssize_t>(count)});
           }, py::arg("name"), "The values of one field as float64: (N,) or (N, count).")
      .def("__len__", &io::Cloud::size);
  m.def("read_cloud", &read, py::arg("path"),
        "Read a PCD or PLY file (any name the file system takes, str or bytes). FileNotFoundError when it is "
        "missing; ValueError naming the file and the reason when it is malformed (nothing is read).");
  m.def("write_cloud", &write, py::arg("path"), py::arg("cloud"), py::arg("encoding") = "binary",
        py::arg("width") = 0, py::arg("height") = 0,
        "Write a Cloud, or (N, 3) / (H, W, 3) points, as a PCD file (ascii, binary or binary_compressed).");
}

}  // namespace surfgrasp::python
