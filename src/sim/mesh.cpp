// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: 2026 surfgrasp contributors
#include "surfgrasp/sim/mesh.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>
#include <map>

#include <Eigen/Eigenvalues>
#include <string_view>
#include <utility>

#include "bvh.hpp"
#include "../io/text.hpp"

namespace surfgrasp::sim {
namespace {


std::string on_line(std::size_t line) { return " on line " + std::to_string(line); }

bool parse_double(std::string_view token, double& out) {
  std::uint8_t buf[8];
  if (io::detail::parse_value(token, 'F', 8, buf) != io::detail::ParseStatus::ok) return false;
  std::memcpy(&out, buf, 8);
  return true;
}

// The vertex index of a face corner `a`, `a/t`, `a//n` or `a/t/n`: 1-based, or negative
// (relative to the vertices read so far).
bool parse_corner(std::string_view token, Index vertices_so_far, Index& out) {
  const std::string_view head = token.substr(0, token.find('/'));
  std::uint8_t buf[8];
  if (head.empty() || io::detail::parse_value(head, 'I', 8, buf) != io::detail::ParseStatus::ok) return false;
  std::int64_t k;
  std::memcpy(&k, buf, 8);
  if (k > 0 && k <= vertices_so_far) out = static_cast<Index>(k - 1);
  else if (k < 0 && -k <= vertices_so_far) out = vertices_so_far + static_cast<Index>(k);
  else return false;
  return true;
}

// The statements of OBJ that carry no geometry the simulator uses.
bool skipped_statement(std::string_view key) {
  static constexpr std::string_view kSkipped[] = {"vt", "vn", "vp", "o", "g", "s", "usemtl", "mtllib", "l", "p"};
  return std::find(std::begin(kSkipped), std::end(kSkipped), key) != std::end(kSkipped);
}

}  // namespace

MeshTopology mesh_topology(const TriangleMesh& mesh) {
  std::vector<std::pair<int, int>> edges;
  edges.reserve(3 * mesh.triangles.size());
  for (const Eigen::Vector3i& f : mesh.triangles)
    for (int k = 0; k < 3; ++k) edges.emplace_back(std::minmax(f(k), f((k + 1) % 3)));
  std::sort(edges.begin(), edges.end());
  MeshTopology t;
  for (std::size_t i = 0; i < edges.size();) {
    std::size_t j = i;
    while (j < edges.size() && edges[j] == edges[i]) ++j;
    ++t.edges;
    if (j - i == 1) ++t.boundary_edges;
    else if (j - i > 2) ++t.non_manifold_edges;
    i = j;
  }
  return t;
}

double mesh_area(const TriangleMesh& mesh) {
  double a = 0.0;
  for (const Eigen::Vector3i& f : mesh.triangles)
    a += 0.5 * (mesh.vertices.col(f(1)) - mesh.vertices.col(f(0))).cross(mesh.vertices.col(f(2)) - mesh.vertices.col(f(0))).norm();
  return a;
}

double mesh_volume(const TriangleMesh& mesh) {
  double v = 0.0;  // the signed tetrahedra of the origin and each triangle
  for (const Eigen::Vector3i& f : mesh.triangles)
    v += mesh.vertices.col(f(0)).dot(mesh.vertices.col(f(1)).cross(mesh.vertices.col(f(2)))) / 6.0;
  return v;
}

io::IoResult parse_obj(const char* text, std::size_t size, const std::string& name, TriangleMesh& out) {
  const auto fail = [&name](const std::string& why) { return io::IoResult{false, name + ": " + why}; };
  std::vector<Eigen::Vector3d> vertices;
  std::vector<Eigen::Vector3i> triangles;
  std::vector<std::string_view> tok;
  std::vector<Index> corners;
  std::size_t line_no = 0;
  for (std::size_t pos = 0; pos < size;) {
    std::size_t end = pos;
    while (end < size && text[end] != '\n') ++end;
    const std::string_view line(text + pos, end - pos);
    pos = end + 1;
    ++line_no;
    if (line.find('\0') != std::string_view::npos) return fail("a NUL byte" + on_line(line_no) + ": not a text OBJ file");
    io::detail::split(line.substr(0, line.find('#')), tok);
    if (tok.empty() || skipped_statement(tok[0])) continue;
    if (tok[0] == "v") {
      // x y z, and an optional weight w that the geometry does not use.
      if (tok.size() != 4 && tok.size() != 5)
        return fail("a vertex needs 3 coordinates, found " + std::to_string(tok.size() - 1) + on_line(line_no));
      Eigen::Vector3d v;
      for (int k = 0; k < 3; ++k)
        if (!parse_double(tok[static_cast<std::size_t>(k) + 1], v(k)) || !std::isfinite(v(k)))
          return fail("vertex coordinate " + io::detail::quoted(tok[static_cast<std::size_t>(k) + 1]) +
                      " is not a finite number" + on_line(line_no));
      if (static_cast<Index>(vertices.size()) >= kMaxMeshElements)
        return fail("more than " + std::to_string(kMaxMeshElements) + " vertices");
      vertices.push_back(v);
    } else if (tok[0] == "f") {
      if (tok.size() < 4)
        return fail("a face needs at least 3 corners, found " + std::to_string(tok.size() - 1) + on_line(line_no));
      corners.clear();
      for (std::size_t k = 1; k < tok.size(); ++k) {
        Index c;
        if (!parse_corner(tok[k], static_cast<Index>(vertices.size()), c))
          return fail("face corner " + io::detail::quoted(tok[k]) + " names no vertex read so far (" +
                      std::to_string(vertices.size()) + ")" + on_line(line_no));
        corners.push_back(c);
      }
      for (std::size_t k = 1; k + 1 < corners.size(); ++k) {  // a fan about the first corner
        const Eigen::Vector3i f(static_cast<int>(corners[0]), static_cast<int>(corners[k]), static_cast<int>(corners[k + 1]));
        if (f(0) == f(1) || f(1) == f(2) || f(0) == f(2))
          return fail("a face uses one vertex twice" + on_line(line_no));
        if (static_cast<Index>(triangles.size()) >= kMaxMeshElements)
          return fail("more than " + std::to_string(kMaxMeshElements) + " triangles");
        triangles.push_back(f);
      }
    } else {
      return fail("unknown statement " + io::detail::quoted(tok[0]) + on_line(line_no));
    }
  }
  if (triangles.empty()) return fail("no face: not a triangle mesh");
  out.vertices.resize(3, static_cast<Index>(vertices.size()));
  for (std::size_t i = 0; i < vertices.size(); ++i) out.vertices.col(static_cast<Index>(i)) = vertices[i];
  out.triangles = std::move(triangles);
  return {};
}

io::IoResult read_obj(const std::string& path, TriangleMesh& out) {
  std::vector<std::uint8_t> bytes;
  io::IoResult r = io::detail::read_file(path, bytes);
  if (!r) return r;
  return parse_obj(reinterpret_cast<const char*>(bytes.data()), bytes.size(), path, out);
}

TriangleMesh make_icosphere(double radius, int levels) {
  const double g = (1.0 + std::sqrt(5.0)) / 2.0;
  std::vector<Eigen::Vector3d> v = {{-1, g, 0}, {1, g, 0}, {-1, -g, 0}, {1, -g, 0}, {0, -1, g}, {0, 1, g},
                                    {0, -1, -g}, {0, 1, -g}, {g, 0, -1}, {g, 0, 1}, {-g, 0, -1}, {-g, 0, 1}};
  std::vector<Eigen::Vector3i> f = {{0, 11, 5}, {0, 5, 1},  {0, 1, 7},   {0, 7, 10}, {0, 10, 11},
                                    {1, 5, 9},  {5, 11, 4}, {11, 10, 2}, {10, 7, 6}, {7, 1, 8},
                                    {3, 9, 4},  {3, 4, 2},  {3, 2, 6},   {3, 6, 8},  {3, 8, 9},
                                    {4, 9, 5},  {2, 4, 11}, {6, 2, 10},  {8, 6, 7},  {9, 8, 1}};
  for (auto& p : v) p.normalize();
  for (int l = 0; l < levels; ++l) {
    std::map<std::pair<int, int>, int> mid;
    const auto middle = [&](int a, int b) {
      const auto key = std::minmax(a, b);
      const auto it = mid.find(key);
      if (it != mid.end()) return it->second;
      v.push_back((v[static_cast<std::size_t>(a)] + v[static_cast<std::size_t>(b)]).normalized());
      return mid[key] = static_cast<int>(v.size()) - 1;
    };
    std::vector<Eigen::Vector3i> next;
    for (const auto& t : f) {
      const int a = middle(t(0), t(1)), b = middle(t(1), t(2)), c = middle(t(2), t(0));
      next.insert(next.end(), {{t(0), a, c}, {t(1), b, a}, {t(2), c, b}, {a, b, c}});
    }
    f.swap(next);
  }
  TriangleMesh m;
  m.vertices.resize(3, static_cast<Index>(v.size()));
  for (std::size_t i = 0; i < v.size(); ++i) m.vertices.col(static_cast<Index>(i)) = radius * v[i];
  m.triangles = f;
  return m;
}

MeshSurface::MeshSurface() = default;
MeshSurface::~MeshSurface() = default;

std::shared_ptr<const MeshSurface> MeshSurface::build(TriangleMesh mesh) {
  const Index nv = mesh.vertices.cols();
  for (const Eigen::Vector3i& f : mesh.triangles)
    if ((f.array() < 0).any() || (f.array() >= nv).any()) return nullptr;
  std::shared_ptr<MeshSurface> s(new MeshSurface());
  s->mesh_ = std::move(mesh);
  const TriangleMesh& m = s->mesh_;
  s->cumulative_area_.reserve(m.triangles.size());
  double total = 0.0;
  for (const Eigen::Vector3i& f : m.triangles) {
    total += 0.5 * (m.vertices.col(f(1)) - m.vertices.col(f(0))).cross(m.vertices.col(f(2)) - m.vertices.col(f(0))).norm();
    s->cumulative_area_.push_back(total);
  }
  if (!(total > 0.0) || !std::isfinite(total)) return nullptr;
  s->area_ = total;
  s->topology_ = mesh_topology(m);
  for (Index i = 0; i < nv; ++i) {
    s->bounds_.extend(m.vertices.col(i));
    s->radius_ = std::max(s->radius_, m.vertices.col(i).norm());
  }
  s->bvh_ = std::make_unique<detail::Bvh>(s->mesh_);
  return s;
}

bool MeshSurface::intersect(const Eigen::Vector3d& origin, const Eigen::Vector3d& dir, double t_min, double& t,
                            Eigen::Vector3d& normal) const {
  int tri;
  if (!bvh_->nearest(origin, dir, t_min, t, tri)) return false;
  const Eigen::Vector3i& f = mesh_.triangles[static_cast<std::size_t>(tri)];
  normal = (mesh_.vertices.col(f(1)) - mesh_.vertices.col(f(0))).cross(mesh_.vertices.col(f(2)) - mesh_.vertices.col(f(0))).normalized();
  return true;
}

Index MeshSurface::crossings(const Eigen::Vector3d& origin, const Eigen::Vector3d& dir) const {
  return bvh_->count(origin, dir);
}

double MeshSurface::signed_distance(const Eigen::Vector3d& p) const {
  const double d = std::sqrt(bvh_->nearest_squared_distance(p));
  if (!topology_.closed()) return d;
  // Inside when most of three rays in unrelated directions cross the surface an odd number of
  // times (a ray through an edge or a vertex may count a crossing twice; three rarely all do).
  static const Eigen::Vector3d kDirections[3] = {Eigen::Vector3d(0.5773, 0.6132, 0.5391),
                                                 Eigen::Vector3d(-0.7071, 0.1304, 0.6951),
                                                 Eigen::Vector3d(0.2182, -0.8729, -0.4364)};
  int odd = 0;
  for (const Eigen::Vector3d& dir : kDirections) odd += static_cast<int>(crossings(p, dir) % 2);
  return odd >= 2 ? -d : d;
}

void MeshSurface::sample(Rng& rng, Eigen::Vector3d& p, Eigen::Vector3d& n) const {
  const double pick = rng.uniform(0.0, area_);
  const auto it = std::upper_bound(cumulative_area_.begin(), cumulative_area_.end(), pick);
  const std::size_t tri = std::min<std::size_t>(static_cast<std::size_t>(it - cumulative_area_.begin()),
                                                mesh_.triangles.size() - 1);
  const Eigen::Vector3i& f = mesh_.triangles[tri];
  const Eigen::Vector3d a = mesh_.vertices.col(f(0)), b = mesh_.vertices.col(f(1)), c = mesh_.vertices.col(f(2));
  // Uniform on the triangle: sqrt of the first draw (one draw per statement).
  const double r1 = std::sqrt(rng.uniform());
  const double r2 = rng.uniform();
  p = (1.0 - r1) * a + r1 * (1.0 - r2) * b + r1 * r2 * c;
  n = (b - a).cross(c - a).normalized();
}

const char* to_string(RestPose pose) {
  switch (pose) {
    case RestPose::upright: return "upright";
    case RestPose::lying: return "lying";
    case RestPose::tilted: return "tilted";
  }
  return "upright";
}

Eigen::Isometry3d rest_on_table(const MeshSurface& surface, RestPose pose, const Eigen::Vector2d& xy, Rng& rng) {
  const TriangleMesh& m = surface.mesh();
  const double yaw = rng.uniform(0.0, 2 * constants::pi<double>);
  const double toss = rng.uniform();
  const double tilt = rng.uniform(10.0, 25.0) * constants::pi<double> / 180.0;
  const double tilt_axis = rng.uniform(0.0, 2 * constants::pi<double>);
  Eigen::Matrix3d R = Eigen::Matrix3d::Identity();
  if (pose == RestPose::lying) {
    // The horizontal principal axes of the surface: its exact second moments, triangle by
    // triangle (the integral of x x^T over a triangle is A/12 (sum v_i v_i^T + s s^T), s = sum v_i).
    Eigen::Vector2d mean = Eigen::Vector2d::Zero();
    Eigen::Matrix2d cov = Eigen::Matrix2d::Zero();
    double total = 0.0;
    for (const Eigen::Vector3i& f : m.triangles) {
      const Eigen::Vector3d a = m.vertices.col(f(0)), b = m.vertices.col(f(1)), c = m.vertices.col(f(2));
      const double w = 0.5 * (b - a).cross(c - a).norm();
      const Eigen::Vector2d s = (a + b + c).head<2>();
      total += w;
      mean += w * s / 3.0;
      cov += w / 12.0 *
             (a.head<2>() * a.head<2>().transpose() + b.head<2>() * b.head<2>().transpose() +
              c.head<2>() * c.head<2>().transpose() + s * s.transpose());
    }
    mean /= total;
    cov = cov / total - mean * mean.transpose();
    const Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> eig(cov);
    const Eigen::Vector2d axis = eig.eigenvectors().col(toss < 0.5 ? 1 : 0);  // the longer, or the other
    R = Eigen::AngleAxisd(constants::pi<double> / 2, Eigen::Vector3d(axis.x(), axis.y(), 0.0)).toRotationMatrix();
  } else if (pose == RestPose::tilted) {
    R = Eigen::AngleAxisd(tilt, Eigen::Vector3d(std::cos(tilt_axis), std::sin(tilt_axis), 0.0)).toRotationMatrix();
  }
  R = Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix() * R;
  Eigen::AlignedBox3d box;
  for (Index i = 0; i < m.vertices.cols(); ++i) box.extend(R * m.vertices.col(i));
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = R;
  T.translation() = Eigen::Vector3d(xy.x() - box.center().x(), xy.y() - box.center().y(), -box.min().z());
  return T;
}

}  // namespace surfgrasp::sim
