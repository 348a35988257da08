// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: 2026 surfgrasp contributors
// Explicit float and double instantiations of every public template: a template that does not
// compile for one scalar fails the library build, not a user's.
#include "surfgrasp/core/neighbor_index.hpp"
#include "surfgrasp/features/normals.hpp"
#include "surfgrasp/features/principal_curvature.hpp"
#include "surfgrasp/features/rsd.hpp"
#include "surfgrasp/descriptors/descriptor.hpp"
#include "surfgrasp/labels/surface_labels.hpp"
#include "surfgrasp/segment/euclidean_clusters.hpp"

namespace surfgrasp {

#define SURFGRASP_INSTANTIATE_FOR_SOURCE(S, Src)                                                 \
  template Normals<S> estimate_normals<S, Src>(PointSpan<S>, const Src&, const NormalParams&, const Execution&); \
  template Rsd<S> estimate_rsd<S, Src>(PointSpan<S>, PointSpan<S>, const Src&, const RsdParams&,      \
                                       const Execution&);                                               \
  template PrincipalCurvatures<S> estimate_principal_curvatures<S, Src>(PointSpan<S>, PointSpan<S>, \
                                                                        const Src&, const Execution&);

#define SURFGRASP_INSTANTIATE(S)                                                                 \
  template class NeighborIndex<S>;                                                                      \
  SURFGRASP_INSTANTIATE_FOR_SOURCE(S, Neighborhoods<S>)                                          \
  SURFGRASP_INSTANTIATE_FOR_SOURCE(S, RadiusSearch<S>)                                           \
  SURFGRASP_INSTANTIATE_FOR_SOURCE(S, KnnSearch<S>)                                              \
  template Clusters euclidean_clusters<S>(PointSpan<S>, const NeighborIndex<S>&, const ClusterParams&); \
  template class VoxelGrid<S>;                                                                   \
  template class VoxelLabeler<S>;                                                                \
  template Status describe<S>(VoxelLabeler<S>&, PointSpan<S>, PointSpan<S>, DescriptorKind,      \
                              VoxelLabelParams, Descriptor&);

SURFGRASP_INSTANTIATE(float)
#if SURFGRASP_WITH_DOUBLE
SURFGRASP_INSTANTIATE(double)
#endif

#undef SURFGRASP_INSTANTIATE
#undef SURFGRASP_INSTANTIATE_FOR_SOURCE

}  // namespace surfgrasp
