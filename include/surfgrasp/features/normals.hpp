// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: 2026 surfgrasp contributors
#pragma once

/// @file
/// Surface normals by principal component analysis of each point's neighbourhood.
///
/// For the neighbours p_j of a point (the point itself included, as PCL does), the normal is
/// the eigenvector of the smallest eigenvalue of the covariance
/// C = 1/N sum (p_j - c)(p_j - c)^T, c = 1/N sum p_j, and the "curvature" (surface variation,
/// Pauly et al. 2002) is lambda_0 / (lambda_0 + lambda_1 + lambda_2). The normal is flipped so
/// that (viewpoint - p) . n >= 0. This is PCL 1.13's NormalEstimation; unlike PCL the
/// covariance is accumulated in double in two passes centred on the mean, so float clouds far
/// from the origin keep their accuracy.

#include "surfgrasp/core/assert.hpp"
#include "surfgrasp/core/image_grid.hpp"
#include "surfgrasp/core/neighbor_index.hpp"
#include "surfgrasp/core/parallel.hpp"
#include "surfgrasp/core/point_span.hpp"

namespace surfgrasp {

/// Parameters of estimate_normals(). Every Params type is in double, whatever the cloud's
/// Scalar; the estimators convert them once.
struct NormalParams {
  Eigen::Vector3d viewpoint = Eigen::Vector3d::Zero();  ///< normals face this point (m)
};

/// Normals and curvature of a cloud (the allocating form's result).
template <class Scalar>
struct Normals {
  Matrix3X<Scalar> normals;            ///< unit normal per point, NaN where undefined
  VectorX<Scalar> curvature;           ///< surface variation in [0, 1/3], NaN where undefined
  std::vector<PointStatus> point_status;  ///< why a value is NaN
  Index valid = 0;                        ///< number of points with status ok
  Status status = Status::ok;             ///< call-level status (mismatched neighbour source)
};

/// Minimum neighbourhood size (query included) for a normal.
inline constexpr Index kMinNormalNeighbors = 3;

/// PCA normal and curvature of one neighbourhood.
/// @param points the cloud the neighbour indices refer to
/// @param nbrs the neighbourhood (should include the point itself)
/// @param at the point whose normal this is (used for the viewpoint flip)
/// @param[out] normal unit normal, or NaN
/// @param[out] curvature surface variation, or NaN
/// @return PointStatus::ok, too_few_neighbors (< 3 finite neighbours) or degenerate (all
/// neighbours coincident or collinear: no unique plane)
template <class Scalar>
PointStatus normal_at(PointSpan<Scalar> points, Span<const Neighbor<Scalar>> nbrs,
                      const Vector3<Scalar>& at, const NormalParams& params,
                      Vector3<Scalar>& normal, Scalar& curvature);

/// Normals of every point of `points`. The neighbour source is a Neighborhoods (list i belongs
/// to point i; from NeighborIndex::knn_all / radius_all over the same points), or a KnnSearch /
/// RadiusSearch over a tree built on the same points, which searches point by point and holds
/// one list at a time.
/// @param[out] normals 3xN, caller-owned
/// @param[out] curvature N, caller-owned
/// @param[out] status N, caller-owned
/// @return the number of points with a defined normal; Status::invalid_argument (nothing
/// written) when the source does not belong to these points.
/// @note Non-finite points get PointStatus::invalid_point; fewer than 3 neighbours give
/// too_few_neighbors; coincident or collinear neighbourhoods give degenerate. All three are NaN
/// in `normals` and `curvature`. With a Neighborhoods source it allocates nothing; a search
/// source allocates its one list per call (none with a `scratch` list).
/// @param exec serial by default; threads give identical results (core/parallel.hpp); an
/// invalid one (negative threads) is Status::invalid_argument
template <class Scalar, class Source>
BatchResult estimate_normals(PointSpan<Scalar> points, const Source& nbrs,
                             const NormalParams& params, MutablePointSpan<Scalar> normals,
                             Eigen::Ref<VectorX<detail::nondeduced_t<Scalar>>> curvature, Span<PointStatus> status,
                             const Execution& exec = {});

/// Allocating form of estimate_normals() (threads as `exec` says: the same results).
template <class Scalar, class Source>
Normals<Scalar> estimate_normals(PointSpan<Scalar> points, const Source& nbrs,
                                 const NormalParams& params = {}, const Execution& exec = {});

}  // namespace surfgrasp

#include "surfgrasp/features/impl/normals_impl.hpp"

// Compiled in the library for float and double (src/instantiate.cpp, the same list): a user of
// surfgrasp::surfgrasp (which defines SURFGRASP_EXTERN_TEMPLATES) links these rather than compiles
// them again; a user of the header-only surfgrasp::headers compiles them.
#if defined(SURFGRASP_EXTERN_TEMPLATES) && SURFGRASP_EXTERN_TEMPLATES
namespace surfgrasp {
#define SURFGRASP_EXTERN_NORMALS(S)                                                                       \
  extern template Normals<S> estimate_normals<S, Neighborhoods<S>>(PointSpan<S>, const Neighborhoods<S>&,     \
                                                                   const NormalParams&, const Execution&);                   \
  extern template Normals<S> estimate_normals<S, RadiusSearch<S>>(PointSpan<S>, const RadiusSearch<S>&,       \
                                                                  const NormalParams&, const Execution&);                    \
  extern template Normals<S> estimate_normals<S, KnnSearch<S>>(PointSpan<S>, const KnnSearch<S>&, const NormalParams&, const Execution&);
SURFGRASP_EXTERN_NORMALS(float)
#if SURFGRASP_WITH_DOUBLE
SURFGRASP_EXTERN_NORMALS(double)
#endif
#undef SURFGRASP_EXTERN_NORMALS
}  // namespace surfgrasp
#endif
