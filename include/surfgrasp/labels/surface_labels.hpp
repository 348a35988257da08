// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: 2026 surfgrasp contributors
#pragma once

/// @file
/// Voxel surface labels (Jain & Argall, Sec. IV-A): a cluster is cut into cubic voxels (2.5 cm
/// by default); each occupied voxel gets a local surface estimate at its centroid against the
/// full cluster and, from it, one of five labels: planar, cylindrical, spherical, edge or
/// corner/noise. Two rule sets:
/// - RSD rules (PCL's getSimpleType, thresholds in metres on [r_min, r_max]), and
/// - principal-curvature rules on the curvatures kappa_1 >= kappa_2 (1/m) that the PCL values
///   [pc1, pc2] give once divided by the neighbourhood's tangential spread (k1, k2 of
///   principal_curvature_at), so that one set of thresholds holds for any radius. The defaults
///   were fitted on simulated Kinect clusters (docs/labels.md).
///
/// Per voxel, as PCL's GRSDEstimation: the neighbours are the cluster points strictly within
/// `radius` of the voxel centroid, and the reference normal is that of the nearest of them
/// (with a finite normal). The `pcl` RSD measures distances from the centroid, as PCL; the
/// `exact` RSD and the curvatures measure them from that nearest surface point, since the chord
/// relation holds between points on the surface.

#include <array>
#include <cmath>
#include <vector>

#include "surfgrasp/features/principal_curvature.hpp"
#include "surfgrasp/features/rsd.hpp"
#include "surfgrasp/labels/voxel_grid.hpp"

namespace surfgrasp {

/// A voxel's surface type; the values are PCL's type numbers (GRSD bins depend on them).
enum class SurfaceLabel : std::uint8_t {
  corner_noise = 0,  ///< corner, noise, or no estimate (too few neighbours)
  planar = 1,
  cylindrical = 2,
  spherical = 3,
  edge = 4,
};
/// Number of surface labels; the transition histograms use one more value for an empty cell.
inline constexpr int kSurfaceLabelCount = 5;
/// The "label" of an empty neighbour cell in the transition histograms.
inline constexpr int kEmptyCell = 5;

constexpr const char* to_string(SurfaceLabel l) noexcept {
  switch (l) {
    case SurfaceLabel::corner_noise: return "corner_noise";
    case SurfaceLabel::planar: return "planar";
    case SurfaceLabel::cylindrical: return "cylindrical";
    case SurfaceLabel::spherical: return "spherical";
    case SurfaceLabel::edge: return "edge";
  }
  return "unknown";
}

/// PCL's RSD thresholds (m), tested in this order (REFERENCE.md, getSimpleType).
struct RsdLabelRules {
  double plane_min_radius = 0.100;     ///< r_min above this: planar
  double cylinder_min_radius = 0.175;  ///< else r_max above this: cylindrical
  double noise_max_radius = 0.015;     ///< else r_min below this: corner/noise
  double sphere_max_spread = 0.050;    ///< else r_max - r_min below this: spherical; else edge
};

/// Label from RSD radii; NaN radii (no estimate) give corner_noise.
constexpr SurfaceLabel label_from_rsd(double r_min, double r_max, const RsdLabelRules& rules = {}) noexcept {
  if (!(r_min == r_min) || !(r_max == r_max)) return SurfaceLabel::corner_noise;  // NaN
  if (r_min > rules.plane_min_radius) return SurfaceLabel::planar;
  if (r_max > rules.cylinder_min_radius) return SurfaceLabel::cylindrical;
  if (r_min < rules.noise_max_radius) return SurfaceLabel::corner_noise;
  if (r_max - r_min < rules.sphere_max_spread) return SurfaceLabel::spherical;
  return SurfaceLabel::edge;
}

/// Principal-curvature thresholds on kappa_1 >= kappa_2 (1/m), tested in this order. The
/// defaults sit between the quantiles of the curvatures measured on simulated Kinect views of
/// planes, cylinders, spheres and box edges (examples/pc_thresholds, docs/labels.md).
struct PcLabelRules {
  double plane_max_k1 = 8.0;         ///< kappa_1 below this (radius of curvature > 12.5 cm): planar
  double noise_min_k2 = 50.0;        ///< else kappa_2 above this: corner/noise
  double edge_min_k1 = 35.0;         ///< else kappa_1 above this: edge (a crease, not a surface)
  double cylinder_max_ratio = 0.35;  ///< else kappa_2 / kappa_1 below this: cylindrical
  double sphere_min_ratio = 0.50;    ///< else kappa_2 / kappa_1 above this: spherical; else edge
};

/// Label from principal curvatures (1/m, any order); NaN gives corner_noise.
inline SurfaceLabel label_from_curvature(double ka, double kb, const PcLabelRules& rules = {}) noexcept {
  if (!(ka == ka) || !(kb == kb)) return SurfaceLabel::corner_noise;
  const double k1 = std::max(std::abs(ka), std::abs(kb));
  const double k2 = std::min(std::abs(ka), std::abs(kb));
  if (k1 < rules.plane_max_k1) return SurfaceLabel::planar;
  if (k2 > rules.noise_min_k2) return SurfaceLabel::corner_noise;
  if (k1 > rules.edge_min_k1) return SurfaceLabel::edge;
  const double ratio = k2 / k1;
  if (ratio < rules.cylinder_max_ratio) return SurfaceLabel::cylindrical;
  if (ratio > rules.sphere_min_ratio) return SurfaceLabel::spherical;
  return SurfaceLabel::edge;
}

/// Which per-voxel estimates to compute.
enum class LabelSet : std::uint8_t { rsd = 1, pc = 2, both = 3 };

/// Parameters of the voxel labelling.
struct VoxelLabelParams {
  double voxel = 0.025;   ///< voxel edge (m); the paper's 2.5 cm
  /// Radius of the per-voxel neighbourhood (m). PCL 1.13's GRSD uses its voxel edge.
  double radius = 0.025;
  RsdMethod rsd_method = RsdMethod::exact;
  double plane_radius = 0.2;  ///< RSD plane cap (m)
  Index subdivisions = 5;             ///< `pcl` RSD distance bins
  RsdLabelRules rsd_rules{};
  PcLabelRules pc_rules{};
  LabelSet compute = LabelSet::both;
};

/// Labels and estimates of every voxel of a cluster (one entry per VoxelGrid voxel). A
/// VoxelLabeler keeps it and its scratch between calls: reuse one for many clusters and it
/// stops allocating once its buffers fit the largest.
template <class Scalar>
struct VoxelLabels {
  std::vector<SurfaceLabel> rsd_label;  ///< RSD rule set (corner_noise when not computed)
  std::vector<SurfaceLabel> pc_label;   ///< principal-curvature rule set
  std::vector<Scalar> r_min, r_max;     ///< RSD radii (m), NaN where undefined
  std::vector<Scalar> k1, k2;           ///< principal curvatures (1/m), NaN where undefined
  std::vector<Scalar> pc1, pc2;         ///< PCL's principal-curvature values, NaN where undefined
  std::vector<Index> neighbors;         ///< neighbourhood size per voxel
};

/// Voxelizes a cluster and labels its voxels; owns the grid and every buffer.
template <class Scalar>
class VoxelLabeler {
 public:
  /// Label the voxels of `points` (normals: one per point, unit, NaN allowed).
  /// @return ok; empty_input when no point is finite; invalid_argument for a non-positive voxel
  /// or radius, bad RSD parameters, or normals of another size.
  [[nodiscard]] Status label(PointSpan<Scalar> points, PointSpan<Scalar> normals,
                             const VoxelLabelParams& params);

  const VoxelGrid<Scalar>& grid() const { return grid_; }
  const VoxelLabels<Scalar>& labels() const { return labels_; }
  Index size() const { return grid_.size(); }

 private:
  VoxelGrid<Scalar> grid_;
  VoxelLabels<Scalar> labels_;
  std::vector<Neighbor<Scalar>> nbrs_;
  RsdWorkspace rsd_ws_;
};

template <class Scalar>
Status VoxelLabeler<Scalar>::label(PointSpan<Scalar> points, PointSpan<Scalar> normals,
                                   const VoxelLabelParams& params) {
  VoxelLabels<Scalar>& L = labels_;
  const auto clear = [&L]() {
    L.rsd_label.clear(); L.pc_label.clear(); L.r_min.clear(); L.r_max.clear();
    L.k1.clear(); L.k2.clear(); L.pc1.clear(); L.pc2.clear(); L.neighbors.clear();
  };
  clear();
  // The lengths in the cloud's precision.
  const Scalar voxel = static_cast<Scalar>(params.voxel), radius = static_cast<Scalar>(params.radius);
  if (normals.cols() != points.cols() || !(radius > Scalar(0)) || !(static_cast<Scalar>(params.plane_radius) > Scalar(0)) ||
      params.subdivisions < 1 || params.subdivisions > 64)
    return Status::invalid_argument;
  const Status built = grid_.build(points, voxel);
  if (built != Status::ok) return built;
  const Index nv = grid_.size();
  const Scalar nan = constants::nan<Scalar>;
  const auto unz = static_cast<std::size_t>(nv);
  L.rsd_label.assign(unz, SurfaceLabel::corner_noise);
  L.pc_label.assign(unz, SurfaceLabel::corner_noise);
  L.r_min.assign(unz, nan); L.r_max.assign(unz, nan);
  L.k1.assign(unz, nan); L.k2.assign(unz, nan);
  L.pc1.assign(unz, nan); L.pc2.assign(unz, nan);
  L.neighbors.assign(unz, 0);
  const bool want_rsd = (static_cast<int>(params.compute) & 1) != 0;
  const bool want_pc = (static_cast<int>(params.compute) & 2) != 0;
  RsdParams rp;
  rp.method = params.rsd_method;
  rp.radius = radius;
  rp.plane_radius = params.plane_radius;
  rp.subdivisions = params.subdivisions;

  for (Index v = 0; v < nv; ++v) {
    const Vector3<Scalar>& c = grid_.centroid(v);
    grid_.radius(points, c, radius, nbrs_);
    const auto uv = static_cast<std::size_t>(v);
    L.neighbors[uv] = static_cast<Index>(nbrs_.size());
    // The reference: the nearest neighbour with a finite normal (ties by index, as a sorted
    // search lists them), moved to the front.
    std::size_t best = nbrs_.size();
    for (std::size_t j = 0; j < nbrs_.size(); ++j) {
      if (!is_finite_point(normals.col(nbrs_[j].index))) continue;
      if (best == nbrs_.size() || nbrs_[j].sq_dist < nbrs_[best].sq_dist ||
          (nbrs_[j].sq_dist == nbrs_[best].sq_dist && nbrs_[j].index < nbrs_[best].index))
        best = j;
    }
    if (best == nbrs_.size()) continue;  // no usable normal: corner/noise, NaN estimates
    std::swap(nbrs_[0], nbrs_[best]);
    const Index ref = nbrs_[0].index;
    const Vector3<Scalar> q = points.col(ref);
    const Vector3<Scalar> nq = normals.col(ref);
    const Span<const Neighbor<Scalar>> list(nbrs_.data(), nbrs_.size());
    if (want_rsd) {
      Scalar rmin = nan, rmax = nan;
      if (params.rsd_method == RsdMethod::pcl) {
        rsd_pcl_at<Scalar>(normals, list, rp, rmin, rmax);
      } else {
        rsd_ws_.reserve(static_cast<Index>(nbrs_.size()));
        rsd_exact_at<Scalar>(q, nq, points, normals, list, rp, rsd_ws_, rmin, rmax);
      }
      L.r_min[uv] = rmin;
      L.r_max[uv] = rmax;
      L.rsd_label[uv] = label_from_rsd(double(rmin), double(rmax), params.rsd_rules);
    }
    if (want_pc) {
      PrincipalCurvature<Scalar> pc;
      principal_curvature_at<Scalar>(q, nq, points, normals, list, pc);
      L.pc1[uv] = pc.pc1;
      L.pc2[uv] = pc.pc2;
      L.k1[uv] = pc.k1;
      L.k2[uv] = pc.k2;
      L.pc_label[uv] = label_from_curvature(double(pc.k1), double(pc.k2), params.pc_rules);
    }
  }
  return Status::ok;
}

}  // namespace surfgrasp

// Compiled in the library for float and double (src/instantiate.cpp, the same list): a user of
// surfgrasp::surfgrasp (which defines SURFGRASP_EXTERN_TEMPLATES) links these rather than compiles
// them again; a user of the header-only surfgrasp::headers compiles them.
#if defined(SURFGRASP_EXTERN_TEMPLATES) && SURFGRASP_EXTERN_TEMPLATES
namespace surfgrasp {
#define SURFGRASP_EXTERN_LABELER(S) extern template class VoxelLabeler<S>;
SURFGRASP_EXTERN_LABELER(float)
#if SURFGRASP_WITH_DOUBLE
SURFGRASP_EXTERN_LABELER(double)
#endif
#undef SURFGRASP_EXTERN_LABELER
}  // namespace surfgrasp
#endif
