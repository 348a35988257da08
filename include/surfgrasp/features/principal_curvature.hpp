// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: 2026 surfgrasp contributors
#pragma once

/// @file
/// Principal curvatures as PCL 1.13's PrincipalCurvaturesEstimation defines them, plus the same
/// quantity expressed as curvature in 1/m.
///
/// For a query with unit normal n_q and neighbours j (the query included), the neighbour normals
/// are projected on the tangent plane, p_j = (I - n_q n_q^T) n_j, and their covariance
/// M = sum (p_j - pbar)(p_j - pbar)^T is decomposed. PCL's values are pc1 = lambda_max / N and
/// pc2 = lambda_mid / N, and the principal direction is lambda_max's eigenvector (its sign is not
/// defined). They are dimensionless and depend on the neighbourhood's size: on a disc of radius
/// rho on a sphere of radius r, pc ~ rho^2 / (4 r^2).
///
/// Since p_j ~ -S t_j for a tangent offset t_j (S the shape operator), M/N ~ S Cov(t) S; with
/// sigma_t^2 the mean per-axis variance of the tangent offsets, k_i = sqrt(pc_i) / sigma_t is
/// the principal curvature |kappa_i| in 1/m, independent of the neighbourhood size (exact for an
/// isotropic neighbourhood; it reads the magnitude, not the sign).

#include "surfgrasp/core/assert.hpp"
#include "surfgrasp/core/image_grid.hpp"
#include "surfgrasp/core/neighbor_index.hpp"
#include "surfgrasp/core/parallel.hpp"
#include "surfgrasp/core/point_span.hpp"

namespace surfgrasp {

/// Principal curvatures of one point.
template <class Scalar>
struct PrincipalCurvature {
  Scalar pc1;                 ///< PCL's pc1 = lambda_max / N (dimensionless)
  Scalar pc2;                 ///< PCL's pc2 = lambda_mid / N (dimensionless)
  Vector3<Scalar> direction;  ///< unit eigenvector of lambda_max, in the tangent plane
  Scalar k1;                  ///< |kappa_1| = sqrt(pc1) / sigma_t (1/m)
  Scalar k2;                  ///< |kappa_2| = sqrt(pc2) / sigma_t (1/m)
};

/// Principal curvatures of a cloud (the allocating form's result).
template <class Scalar>
struct PrincipalCurvatures {
  VectorX<Scalar> pc1, pc2;         ///< PCL's values, NaN where undefined
  Matrix3X<Scalar> direction;       ///< principal direction per point, NaN where undefined
  VectorX<Scalar> k1, k2;           ///< curvatures (1/m), NaN where undefined
  std::vector<PointStatus> point_status;  ///< why a value is NaN
  Index valid = 0;                        ///< number of points with status ok
  Status status = Status::ok;             ///< call-level status (mismatched neighbour source)
};

/// Minimum neighbourhood size (query included) for principal curvatures.
inline constexpr Index kMinCurvatureNeighbors = 3;

/// Principal curvatures at one query with reference normal `nq` over the neighbour list. The
/// tangent plane is the one orthogonal to `nq`'s direction (its length does not matter).
/// Neighbours with a non-finite point or normal are left out (PCL returns NaN for the whole
/// point when one neighbour normal is NaN).
/// @return ok; invalid_point for a non-finite query or a non-finite or zero normal;
/// too_few_neighbors for fewer than
/// 3 neighbours with finite normals; degenerate when the neighbours' tangent offsets have no
/// spread (coincident points: k1, k2 undefined; pc1, pc2 and direction are still written).
template <class Scalar>
PointStatus principal_curvature_at(const Vector3<Scalar>& q, const Vector3<Scalar>& nq,
                                   PointSpan<Scalar> points, PointSpan<Scalar> normals,
                                   Span<const Neighbor<Scalar>> nbrs,
                                   PrincipalCurvature<Scalar>& out);

/// Output views for estimate_principal_curvatures() (all caller-owned, N each).
template <class Scalar>
struct PrincipalCurvatureOut {
  Eigen::Ref<VectorX<Scalar>> pc1;
  Eigen::Ref<VectorX<Scalar>> pc2;
  MutablePointSpan<Scalar> direction;
  Eigen::Ref<VectorX<Scalar>> k1;
  Eigen::Ref<VectorX<Scalar>> k2;
  Span<PointStatus> point_status;
};

/// Principal curvatures of every point. The neighbour source is a Neighborhoods (list i belongs
/// to point i) or a KnnSearch / RadiusSearch over a tree on the same points.
/// @return the number of points with status ok; Status::invalid_argument (nothing written) when
/// the source or the normals do not belong to these points. With a Neighborhoods source it
/// allocates nothing. `exec`: serial by default; threads give identical results
/// (core/parallel.hpp).
template <class Scalar, class Source>
BatchResult estimate_principal_curvatures(PointSpan<Scalar> points, PointSpan<Scalar> normals,
                                          const Source& nbrs, PrincipalCurvatureOut<Scalar> out,
                                          const Execution& exec = {});

/// Allocating form of estimate_principal_curvatures().
template <class Scalar, class Source>
PrincipalCurvatures<Scalar> estimate_principal_curvatures(PointSpan<Scalar> points,
                                                          PointSpan<Scalar> normals,
                                                          const Source& nbrs, const Execution& exec = {});

}  // namespace surfgrasp

#include "surfgrasp/features/impl/principal_curvature_impl.hpp"

// Compiled in the library for float and double (src/instantiate.cpp, the same list): a user of
// surfgrasp::surfgrasp (which defines SURFGRASP_EXTERN_TEMPLATES) links these rather than compiles
// them again; a user of the header-only surfgrasp::headers compiles them.
#if defined(SURFGRASP_EXTERN_TEMPLATES) && SURFGRASP_EXTERN_TEMPLATES
namespace surfgrasp {
#define SURFGRASP_EXTERN_PC(S)                                                                                   \
  extern template PrincipalCurvatures<S> estimate_principal_curvatures<S, Neighborhoods<S>>(PointSpan<S>, PointSpan<S>, \
                                                                                            const Neighborhoods<S>&, const Execution&);   \
  extern template PrincipalCurvatures<S> estimate_principal_curvatures<S, RadiusSearch<S>>(PointSpan<S>, PointSpan<S>,  \
                                                                                           const RadiusSearch<S>&, const Execution&);     \
  extern template PrincipalCurvatures<S> estimate_principal_curvatures<S, KnnSearch<S>>(PointSpan<S>, PointSpan<S>,     \
                                                                                        const KnnSearch<S>&, const Execution&);
SURFGRASP_EXTERN_PC(float)
#if SURFGRASP_WITH_DOUBLE
SURFGRASP_EXTERN_PC(double)
#endif
#undef SURFGRASP_EXTERN_PC
}  // namespace surfgrasp
#endif
