// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: 2026 surfgrasp contributors
#pragma once

/// @file
/// From the raw points of one object cluster to its GRSD and GPCSD: normals (radius
/// neighbourhoods over a kd-tree, or over the image grid of an organized frame; facing the
/// sensor), voxel labels, transition histograms. One
/// ClusterDescriber keeps the tree, the normals and the labeler between clusters: once its
/// buffers have grown to the largest cluster, describing allocates nothing (with the native
/// kd-tree; nanoflann 1.4.3 frees and reallocates its node pool on every build).

#include "surfgrasp/descriptors/descriptor.hpp"
#include "surfgrasp/features/normals.hpp"

namespace surfgrasp {

/// Everything that fixes a descriptor: a model is trained with one set and must be fed the same.
struct DescriptorSettings {
  double voxel = 0.025;           ///< voxel edge (m), the paper's 2.5 cm
  double radius = 0.025;          ///< per-voxel RSD / curvature neighbourhood (m)
  double normals_radius = 0.02;   ///< normal estimation neighbourhood (m)
  RsdMethod rsd_method = RsdMethod::exact;
  RsdLabelRules rsd_rules{};      ///< GRSD's voxel labels
  PcLabelRules pc_rules{};        ///< GPCSD's voxel labels

  VoxelLabelParams label_params() const {
    VoxelLabelParams p;
    p.voxel = voxel;
    p.radius = radius;
    p.rsd_method = rsd_method;
    p.rsd_rules = rsd_rules;
    p.pc_rules = pc_rules;
    return p;
  }
};

/// The fewest valid points a cluster needs for a descriptor (every simulated capture the models
/// learn from has at least 50: sim::CaptureParams::min_cluster).
inline constexpr Index kMinDescribedPoints = 20;

template <class Scalar>
class ClusterDescriber {
 public:
  /// @param tree how the normals' kd-tree is built (its backend: the default's, nanoflann outside
  /// the firmware profile, is what the built-in models were trained with)
  ClusterDescriber() = default;
  explicit ClusterDescriber(const NeighborIndexParams& tree) : tree_params_(tree) {}

  /// Compute the normals of `points` (facing `viewpoint`, the sensor) and both descriptors.
  /// @return ok, or why not: empty_input (no valid point), invalid_argument (bad settings),
  /// too_few_points (fewer than kMinDescribedPoints valid points), degenerate (fewer than half of
  /// them have a normal: duplicates of one point, a line, or points farther apart than the
  /// normals' radius, as a cloud in millimetres is). The descriptor is all zeros then, and no
  /// class should be drawn from it.
  [[nodiscard]] Status describe(PointSpan<Scalar> points, const DescriptorSettings& settings,
                                Descriptor& grsd_out, Descriptor& gpcsd_out,
                                const Vector3<Scalar>& viewpoint = Vector3<Scalar>::Zero()) {
    grsd_out = Descriptor{};
    gpcsd_out = Descriptor{};
    gpcsd_out.kind = DescriptorKind::gpcsd;
    if (!(settings.normals_radius > 0.0)) return Status::invalid_argument;
    const Status s = normals(points, settings, viewpoint);
    if (s != Status::ok) return s;
    VoxelLabelParams p = settings.label_params();
    p.compute = LabelSet::both;
    const Status l = labeler_.label(points, make_point_span(normals_), p);
    if (l != Status::ok) return l;
    grsd_out.voxels = gpcsd_out.voxels = labeler_.size();
    const TransitionBins g = grsd(labeler_);
    const GpcsdBins c = gpcsd(labeler_);
    std::copy(g.begin(), g.end(), grsd_out.bins.begin());
    std::copy(c.begin(), c.end(), gpcsd_out.bins.begin());
    return Status::ok;
  }

  /// One descriptor only (computes only the estimates it needs); the same statuses.
  [[nodiscard]] Status describe(PointSpan<Scalar> points, const DescriptorSettings& settings, DescriptorKind kind,
                                Descriptor& out, const Vector3<Scalar>& viewpoint = Vector3<Scalar>::Zero()) {
    return describe_impl(points, settings, kind, out, viewpoint, nullptr);
  }

  /// One descriptor, with the normals' neighbours found on `grid` instead of a kd-tree: `grid`
  /// indexes these same points, in this order, on their organized frame (ImageGrid::build with
  /// the cluster's pixels). The neighbourhoods are the kd-tree's; the normals agree to ~1e-16
  /// relative before rounding to Scalar (core/image_grid.hpp, docs/features.md).
  /// @return as describe(); invalid_argument also when `grid` does not index points.cols() points
  [[nodiscard]] Status describe(PointSpan<Scalar> points, const DescriptorSettings& settings, DescriptorKind kind,
                                Descriptor& out, const Vector3<Scalar>& viewpoint, const ImageGrid<Scalar>& grid) {
    return describe_impl(points, settings, kind, out, viewpoint, &grid);
  }

  const VoxelLabeler<Scalar>& labeler() const { return labeler_; }
  /// The normals of the last described cluster, one per point (NaN where undefined).
  PointSpan<Scalar> last_normals() const { return make_point_span(normals_); }
  const NeighborIndexParams& tree_params() const { return tree_params_; }
  void set_tree_params(const NeighborIndexParams& tree) { tree_params_ = tree; }
  /// How the normals are computed: serial by default, threads give identical results.
  void set_execution(const Execution& exec) { exec_ = exec; }
  /// Over the image grid, the normals' stride (GridRadiusSearch::stride): 1, exact, by default.
  void set_grid_stride(Index stride) { grid_stride_ = stride; }
  Index grid_stride() const { return grid_stride_; }
  const Execution& execution() const { return exec_; }

 private:
  Status describe_impl(PointSpan<Scalar> points, const DescriptorSettings& settings, DescriptorKind kind,
                       Descriptor& out, const Vector3<Scalar>& viewpoint, const ImageGrid<Scalar>* grid) {
    out = Descriptor{};
    out.kind = kind;
    if (!(settings.normals_radius > 0.0)) return Status::invalid_argument;
    const Status s = normals(points, settings, viewpoint, grid);
    if (s != Status::ok) return s;
    return surfgrasp::describe(labeler_, points, make_point_span(normals_), kind,
                               settings.label_params(), out);
  }

  Status normals(PointSpan<Scalar> points, const DescriptorSettings& settings, const Vector3<Scalar>& viewpoint,
                 const ImageGrid<Scalar>* grid = nullptr) {
    if (grid == nullptr) {
      const Status b = tree_.build(points, tree_params_);
      if (b != Status::ok) return b;
    } else if (grid->source_size() != points.cols()) {
      return Status::invalid_argument;
    } else if (grid->size() == 0) {
      return Status::empty_input;  // as the tree's build says of no finite point
    }
    const Index valid_points = grid != nullptr ? grid->size() : tree_.size();
    if (valid_points < kMinDescribedPoints) return Status::too_few_points;
    const Index n = static_cast<Index>(points.cols());
    // std::vector, not Eigen matrices: resizing keeps the capacity.
    normals_.resize(static_cast<std::size_t>(n));
    curvature_.resize(static_cast<std::size_t>(n));
    status_.resize(static_cast<std::size_t>(n));
    NormalParams np;
    np.viewpoint = viewpoint.template cast<double>();
    const MutablePointSpan<Scalar> nrm(normals_.empty() ? nullptr : normals_.front().data(), 3, n,
                                       Eigen::OuterStride<>(3));
    const Eigen::Map<VectorX<Scalar>> curv(curvature_.data(), n);
    const Scalar radius = static_cast<Scalar>(settings.normals_radius);
    BatchResult r;
    if (grid != nullptr) {
      GridRadiusSearch<Scalar> src{*grid, radius};
      src.scratch = &list_;
      src.stride = grid_stride_;
      src.moment_scratch = &anchor_row_;
      r = estimate_normals(points, src, np, nrm, curv, Span<PointStatus>(status_), exec_);
    } else {
      RadiusSearch<Scalar> src{tree_, radius};
      src.scratch = &list_;
      r = estimate_normals(points, src, np, nrm, curv, Span<PointStatus>(status_), exec_);
    }
    if (r.status != Status::ok) return r.status;
    // Voxel labels over a cluster that is mostly without normals describe nothing real.
    return 2 * r.valid < valid_points ? Status::degenerate : Status::ok;
  }

  NeighborIndexParams tree_params_;
  Execution exec_{};
  Index grid_stride_ = 1;
  std::vector<GridAnchor> anchor_row_;
  NeighborIndex<Scalar> tree_;
  std::vector<Vector3<Scalar>> normals_;
  std::vector<Scalar> curvature_;
  std::vector<PointStatus> status_;
  std::vector<Neighbor<Scalar>> list_;
  VoxelLabeler<Scalar> labeler_;
};

}  // namespace surfgrasp
