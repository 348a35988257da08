// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: 2026 surfgrasp contributors
#pragma once

/// @file
/// A global descriptor of one object cluster as a value (GRSD or GPCSD), how to compute it from
/// points and normals, and the normalisation that turns it into the classifier's input.
///
/// Network input (both descriptors): the 21 transition bins divided by their sum, so that the
/// input does not depend on the object's size or the sampling density; for GPCSD the three
/// voxel counts divided by the number of voxels. An empty descriptor gives all zeros.

#include <cstring>
#include <string_view>

#include "surfgrasp/descriptors/gpcsd.hpp"

namespace surfgrasp {

enum class DescriptorKind : std::uint8_t { grsd, gpcsd };
inline constexpr int kMaxDescriptorBins = kGpcsdBins;

constexpr int descriptor_size(DescriptorKind k) noexcept { return k == DescriptorKind::grsd ? kGrsdBins : kGpcsdBins; }
constexpr const char* to_string(DescriptorKind k) noexcept { return k == DescriptorKind::grsd ? "grsd" : "gpcsd"; }
/// Parse "grsd" / "gpcsd"; false for anything else.
constexpr bool parse_descriptor_kind(std::string_view s, DescriptorKind& out) noexcept {
  if (s == "grsd") { out = DescriptorKind::grsd; return true; }
  if (s == "gpcsd") { out = DescriptorKind::gpcsd; return true; }
  return false;
}

/// A GRSD (21 bins) or GPCSD (24 bins) of one cluster, raw counts.
struct Descriptor {
  DescriptorKind kind = DescriptorKind::grsd;
  std::array<float, kMaxDescriptorBins> bins{};  ///< the first size() are used
  Index voxels = 0;                              ///< occupied voxels of the cluster
  int size() const { return descriptor_size(kind); }
};

/// Label `points` with `labeler` and compute the descriptor `kind` into `out` (only the
/// estimates the descriptor needs are computed). Reuse the labeler across clusters.
/// @return the labeler's status (empty_input, invalid_argument, ...); `out` is all zeros then.
template <class Scalar>
Status describe(VoxelLabeler<Scalar>& labeler, PointSpan<Scalar> points, PointSpan<Scalar> normals,
                DescriptorKind kind, VoxelLabelParams params, Descriptor& out) {
  out = Descriptor{};
  out.kind = kind;
  params.compute = kind == DescriptorKind::grsd ? LabelSet::rsd : LabelSet::pc;
  const Status s = labeler.label(points, normals, params);
  if (s != Status::ok) return s;
  out.voxels = labeler.size();
  if (kind == DescriptorKind::grsd) {
    const TransitionBins b = grsd(labeler);
    std::memcpy(out.bins.data(), b.data(), sizeof(b));
  } else {
    const GpcsdBins b = gpcsd(labeler);
    std::memcpy(out.bins.data(), b.data(), sizeof(b));
  }
  return Status::ok;
}

/// The classifier's input for `d` (see the file comment) into x[0 .. d.size()).
inline void network_input(const Descriptor& d, float* x) noexcept {
  double sum = 0.0;
  for (int b = 0; b < kGrsdBins; ++b) sum += d.bins[static_cast<std::size_t>(b)];
  for (int b = 0; b < kGrsdBins; ++b) x[b] = sum > 0.0 ? static_cast<float>(d.bins[static_cast<std::size_t>(b)] / sum) : 0.0f;
  for (int b = kGrsdBins; b < d.size(); ++b)
    x[b] = d.voxels > 0 ? d.bins[static_cast<std::size_t>(b)] / static_cast<float>(d.voxels) : 0.0f;
}

}  // namespace surfgrasp

// Compiled in the library for float and double (src/instantiate.cpp, the same list): a user of
// surfgrasp::surfgrasp (which defines SURFGRASP_EXTERN_TEMPLATES) links these rather than compiles
// them again; a user of the header-only surfgrasp::headers compiles them.
#if defined(SURFGRASP_EXTERN_TEMPLATES) && SURFGRASP_EXTERN_TEMPLATES
namespace surfgrasp {
#define SURFGRASP_EXTERN_DESCRIBE(S)                                                                 \
  extern template Status describe<S>(VoxelLabeler<S>&, PointSpan<S>, PointSpan<S>, DescriptorKind, \
                                     VoxelLabelParams, Descriptor&);
SURFGRASP_EXTERN_DESCRIBE(float)
#if SURFGRASP_WITH_DOUBLE
SURFGRASP_EXTERN_DESCRIBE(double)
#endif
#undef SURFGRASP_EXTERN_DESCRIBE
}  // namespace surfgrasp
#endif
