// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: 2026 surfgrasp contributors
#pragma once

/// @file
/// RSD, the radius-based surface descriptor (Marton et al. 2010; Jain & Argall, Sec. III-A):
/// the minimum and maximum radius [r_min, r_max] of the surface around a point, from how the
/// angle between normals grows with distance. Two points at chord distance d on a circle of
/// radius r whose normals differ by alpha satisfy d = sqrt(2) r sqrt(1 - cos alpha).
///
/// Two estimators share one interface:
/// - RsdMethod::exact (the default): every neighbour j gives one equation of the chord relation,
///   2 (1 - cos alpha_j) = d_j^2 t_j^T A t_j, where t_j is the unit tangent-plane direction to
///   the neighbour and A = S^2 the square of the surface's shape operator. A robust (Cauchy
///   IRLS) least-squares fit gives A; its eigenvalues are kappa_max^2 and kappa_min^2, and
///   r_min = 1/kappa_max, r_max = 1/kappa_min, capped at the plane radius. Exact on spheres and
///   cylinders; see docs/features.md.
/// - RsdMethod::pcl: PCL 1.13's RSDEstimation reproduced number for number: per distance bin
///   the min and max angle, two line fits d = r alpha through the bin centres, the plane cap and
///   the 1.1 / 0.9 correction factors. It is biased (r_min low, r_max high on a sphere).

#include "surfgrasp/core/assert.hpp"
#include "surfgrasp/core/image_grid.hpp"
#include "surfgrasp/core/neighbor_index.hpp"
#include "surfgrasp/core/parallel.hpp"
#include "surfgrasp/core/point_span.hpp"

namespace surfgrasp {

/// Which RSD estimator to run.
enum class RsdMethod : std::uint8_t {
  exact,  ///< unbiased fit of the chord relation over all neighbours (default)
  pcl,    ///< PCL 1.13's binned estimator, number for number
};

/// Factor PCL applies to the radius fitted through the per-bin minimum angles (PCL 1.13
/// rsd.hpp, "small correction of the systematic error ... with nr_subdiv_ = 5").
inline constexpr float kPclRsdMinAngleFactor = 1.1f;
/// Factor PCL applies to the radius fitted through the per-bin maximum angles (same source).
inline constexpr float kPclRsdMaxAngleFactor = 0.9f;

/// Parameters of the RSD estimators.
struct RsdParams {
  RsdMethod method = RsdMethod::exact;  ///< estimator
  /// Radius of the neighbourhood (m). The `pcl` method bins distances in [0, radius) and
  /// ignores neighbours farther than this; give the radius of the search that made the lists.
  /// Like the other lengths, used in the cloud's Scalar (as PCL keeps it in float).
  double radius = 0.02;
  double plane_radius = 0.2;  ///< radii above this are "plane" and capped to it (m)
  Index subdivisions = 5;             ///< `pcl` only: number of distance bins, in [1, 64]
};

/// RSD radii of a cloud (the allocating form's result).
template <class Scalar>
struct Rsd {
  VectorX<Scalar> r_min;            ///< minimum radius (m), NaN where undefined
  VectorX<Scalar> r_max;            ///< maximum radius (m), NaN where undefined
  std::vector<PointStatus> point_status;  ///< why a value is NaN
  Index valid = 0;                        ///< number of points with status ok
  Status status = Status::ok;             ///< call-level status (invalid parameters)
};

/// Scratch of the `exact` estimator: one row of the chord-relation fit y = x . (a11, a12, a22)
/// per neighbour, kept as four columns x0 | x1 | x2 | y of one buffer (see rsd_impl.hpp).
/// Reserve it once for the largest neighbourhood and no estimate allocates.
struct RsdWorkspace {
  std::vector<double> columns;
  /// + 1 row: a zero row pads odd counts.
  void reserve(Index max_neighbors) { columns.reserve(4 * (static_cast<std::size_t>(max_neighbors) + 1)); }
};

/// The `exact` estimator at one query.
/// @param q the query position (a cloud point, or any point such as a voxel centroid)
/// @param nq the reference normal (unit)
/// @param nbrs neighbours of q; entries at distance 0 from q (the query itself) are skipped
/// @return ok; invalid_point for a non-finite q or nq; too_few_neighbors when fewer than 3
/// neighbours have a finite normal and a tangential offset; degenerate when their tangent
/// directions do not span the tangent plane (all on one line through q).
template <class Scalar>
PointStatus rsd_exact_at(const Vector3<Scalar>& q, const Vector3<Scalar>& nq,
                         PointSpan<Scalar> points, PointSpan<Scalar> normals,
                         Span<const Neighbor<Scalar>> nbrs, const RsdParams& params,
                         RsdWorkspace& ws, Scalar& r_min, Scalar& r_max);

/// The `pcl` estimator on a sorted neighbour list, exactly as PCL's computeRSD: the first entry
/// is the reference (its normal is the reference normal, and it is not binned); distances are
/// the square roots of the lists' squared distances.
/// @return ok; invalid_point when the reference normal is not finite (PCL writes 0.9 and 1.1
/// times plane_radius there); too_few_neighbors for a list of fewer than 2 entries (PCL writes 0
/// and 0 there). Both give NaN radii. Neighbours with a NaN normal are skipped, as in PCL.
/// @note A neighbour at exactly `radius` falls into the last bin (PCL indexes one past the end).
template <class Scalar>
PointStatus rsd_pcl_at(PointSpan<Scalar> normals, Span<const Neighbor<Scalar>> sorted_nbrs,
                       const RsdParams& params, Scalar& r_min, Scalar& r_max);

/// RSD of every point. The neighbour source is a Neighborhoods (list i belongs to point i) or a
/// RadiusSearch over a tree on the same points (searched point by point, bounded memory).
/// @param normals from estimate_normals() (NaN normals are skipped as neighbours)
/// @param[out] r_min, r_max, status caller-owned, N each
/// @return the number of points with defined radii; Status::invalid_argument (and nothing
/// written) when radius or plane_radius is not positive, subdivisions is outside [1, 64], or the
/// source does not belong to these points.
/// @note The `pcl` method takes each list's first entry as the reference: every NeighborIndex list,
/// sorted or not, starts with the nearest point (the query itself). Allocates only the
/// workspace, once per call (once per thread).
/// @param exec serial by default; threads give identical results (core/parallel.hpp)
template <class Scalar, class Source>
BatchResult estimate_rsd(PointSpan<Scalar> points, PointSpan<Scalar> normals, const Source& nbrs,
                         const RsdParams& params,
                         Eigen::Ref<VectorX<detail::nondeduced_t<Scalar>>> r_min,
                         Eigen::Ref<VectorX<detail::nondeduced_t<Scalar>>> r_max, Span<PointStatus> status,
                         const Execution& exec = {});

/// Allocating form of estimate_rsd().
template <class Scalar, class Source>
Rsd<Scalar> estimate_rsd(PointSpan<Scalar> points, PointSpan<Scalar> normals, const Source& nbrs,
                         const RsdParams& params = {}, const Execution& exec = {});

}  // namespace surfgrasp

#include "surfgrasp/features/impl/rsd_impl.hpp"

// Compiled in the library for float and double (src/instantiate.cpp, the same list): a user of
// surfgrasp::surfgrasp (which defines SURFGRASP_EXTERN_TEMPLATES) links these rather than compiles
// them again; a user of the header-only surfgrasp::headers compiles them.
#if defined(SURFGRASP_EXTERN_TEMPLATES) && SURFGRASP_EXTERN_TEMPLATES
namespace surfgrasp {
#define SURFGRASP_EXTERN_RSD(S)                                                                            \
  extern template Rsd<S> estimate_rsd<S, Neighborhoods<S>>(PointSpan<S>, PointSpan<S>, const Neighborhoods<S>&, \
                                                           const RsdParams&, const Execution&);                               \
  extern template Rsd<S> estimate_rsd<S, RadiusSearch<S>>(PointSpan<S>, PointSpan<S>, const RadiusSearch<S>&,   \
                                                          const RsdParams&, const Execution&);                                \
  extern template Rsd<S> estimate_rsd<S, KnnSearch<S>>(PointSpan<S>, PointSpan<S>, const KnnSearch<S>&,         \
                                                       const RsdParams&, const Execution&);
SURFGRASP_EXTERN_RSD(float)
#if SURFGRASP_WITH_DOUBLE
SURFGRASP_EXTERN_RSD(double)
#endif
#undef SURFGRASP_EXTERN_RSD
}  // namespace surfgrasp
#endif
