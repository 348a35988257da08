// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: 2026 surfgrasp contributors
#pragma once

/// @file
/// A table-top frame to a list of objects (Jain & Argall, Sec. V, front half; docs/scene.md):
///
///   support plane -> the points standing on it -> Euclidean clusters (the image grid on organized
///   frames, the kd-tree otherwise) -> per cluster: normals, GRSD or GPCSD, MLP class -> the
///   class's primitive fitted (sphere, cylinder, box on the support) -> the object's pose.
///
/// The class picks the model, as in the paper. The fit vetoes the class when it fails, when it
/// explains less than `veto_min_inlier_fraction` of the cluster, or when the object it describes
/// could not be resting on the table as seen: a cylinder tilted between `upright_max_angle` from
/// standing and as far from lying, or lying with its axis not one radius above the table (and no
/// cylinder standing on the table fits either); a sphere whose centre is not one radius above the
/// table; a sphere or cylinder whose radius exceeds the cluster's whole extent (a large curved
/// surface seen through a small patch). The model with the most inliers among the other two is
/// then taken instead, if it passes those checks itself, and the object says so (`veto`); when
/// neither does, the class's own fit stays, marked `plausible = false`.

#include <vector>

#include <Eigen/Geometry>

#include "surfgrasp/classify/mlp.hpp"
#include "surfgrasp/descriptors/cluster_describer.hpp"
#include "surfgrasp/fit/box.hpp"
#include "surfgrasp/fit/footprint.hpp"
#include "surfgrasp/segment/euclidean_clusters.hpp"
#include "surfgrasp/segment/support_plane.hpp"

namespace surfgrasp {

struct SceneParams {
  SupportPlaneParams support{};
  double cluster_tolerance = 0.02;  ///< objects at least this far apart are separate (m); the paper assumes 3 cm
  Index min_cluster = 150;          ///< smaller clusters are noise, not objects (points)
  Index max_cluster = 200000;
  bool use_grid = true;             ///< cluster organized frames over the image grid
  int grid_window = 2;              ///< pixels (see grid_clusters)
  DescriptorKind descriptor = DescriptorKind::grsd;
  const MlpModel* model = nullptr;  ///< nullptr: the built-in model of `descriptor`
  double fit_threshold = 0.006;     ///< inlier distance of the primitive fits (m)
  RadiusLimits radius_limits{0.01, 0.3};
  double veto_min_inlier_fraction = 0.5;
  double upright_max_angle = 0.2;   ///< rad: a cylinder this close to the plane normal stands; this close to the plane, lies
  /// A footprint at least this round (4 pi area / perimeter^2 of its hull on the support) makes a
  /// standing cylinder of its circle where the side fit fails or explains too little: discs and
  /// flat cans, whose side band is short (a square scores 0.785, a disc 1).
  double round_footprint = 0.92;
  double confident_min_inliers = 0.6;  ///< SceneObject::confident: of the cluster's points
  double confident_min_score = 0.7;    ///< SceneObject::confident: the MLP's score of the final class
  std::uint64_t seed = 1;           ///< RANSAC seeds derive from it
  Eigen::Vector3d viewpoint = Eigen::Vector3d::Zero();  ///< the sensor, for the normals
  /// The kd-trees (the normals', the clusters' of an unorganized frame): the cell grid by default.
  /// Every backend finds the same neighbours, unsorted lists in another order (so normals differ
  /// in their last bits); the built-in models reproduce byte for byte on the grid's normals and
  /// were first trained on nanoflann's. The native tree rebuilds and searches without allocating:
  /// the Pipeline's choice.
  NeighborBackend tree = kDefaultNeighborBackend;
  /// The clusters' normals, serial by default; with threads, the same results (core/parallel.hpp).
  Execution execution{};
  /// On an organized frame whose points sit on a pinhole grid (fit_grid_projection, slack at most
  /// `grid_max_slack` px; a fit carried from the last frame is re-measured on this frame's
  /// clusters), find the normals' neighbours on the image grid instead of a kd-tree: the same
  /// neighbours, about twice as fast (core/image_grid.hpp, docs/features.md).
  bool grid_normals = true;
  double grid_max_slack = 1.0;  ///< px; a larger slack only widens the windows, it stays exact
  /// px: an organized frame whose pinhole fit leaves a larger slack is not laid out as its
  /// width x height says, and is analysed as unorganized (SceneResult::layout). A real frame's
  /// slack is a rounding error; a transposed one's is hundreds of pixels.
  double layout_max_slack = 8.0;
  /// With the grid's normals, their stride (GridRadiusSearch::stride): 1, every point's own
  /// neighbourhood, exact; s > 1, the neighbourhoods of every s-th pixel of every s-th row only,
  /// each point taking the normal of the nearest such pixel (its own when that pixel is not in
  /// the cluster): about s^2 fewer, an approximation for frame rate that docs/features.md
  /// measures against the exact normals.
  Index grid_normal_stride = 1;
};

/// Where an object is: its frame (axes: the primitive's, see SceneObject) and its size.
struct ObjectPose {
  Eigen::Vector3d center = Eigen::Vector3d::Zero();
  Eigen::Quaterniond orientation = Eigen::Quaterniond::Identity();  ///< object frame in the cloud's frame
  Eigen::Vector3d dimensions = Eigen::Vector3d::Zero();             ///< full sizes along the frame's axes (m)
};

/// Why the fit overruled the classifier.
enum class Veto : std::uint8_t {
  none = 0,
  fit_failed,       ///< the class's model could not be fitted
  few_inliers,      ///< it explained too little of the cluster
  implausible_pose, ///< a cylinder neither standing nor lying, a sphere not resting on the table
  round_footprint,  ///< a flat box whose footprint is round: the standing cylinder on it explains as much
};

constexpr const char* to_string(Veto v) noexcept {
  switch (v) {
    case Veto::none: return "none";
    case Veto::fit_failed: return "fit_failed";
    case Veto::few_inliers: return "few_inliers";
    case Veto::round_footprint: return "round_footprint";
    case Veto::implausible_pose: return "implausible_pose";
  }
  return "unknown";
}

struct SceneObject {
  Index id = 0;
  std::vector<Index> indices;  ///< into the input cloud, ascending
  Eigen::Vector3d centroid = Eigen::Vector3d::Zero();
  Classification classification{};           ///< the MLP's verdict
  PrimitiveClass cls = PrimitiveClass::box;  ///< the class the primitive was fitted for
  Veto veto = Veto::none;                    ///< not none: cls is the best other fit's, not the MLP's
  bool plausible = true;                     ///< false: the fit fails the veto's checks and nothing better passed
  /// The descriptor and the fit agree that this is a box, a cylinder or a sphere: plausible, the
  /// primitive explains `confident_min_inliers` of the cluster and the MLP gives its class
  /// `confident_min_score`. False for most objects that are none of the three (a mug, a shoe),
  /// which keep their nearest class (docs/scene.md).
  bool confident = false;
  Status fit_status = Status::ok;
  Sphere sphere{};      ///< when cls == sphere
  Cylinder cylinder{};  ///< when cls == cylinder; axis pointing away from the table; a standing one spans
                        ///< from the table to the object's top
  Box box{};            ///< when cls == box
  Index inliers = 0;    ///< points on the primitive's surface (a cylinder's: its side's and its end discs')
  double rms = 0.0;     ///< of the fit (m)
  /// sphere: axes of the support's frame, dimensions 2r; cylinder: z = axis, x horizontal,
  /// dimensions (2r, 2r, height); box: its axes and extents.
  ObjectPose pose{};
};

/// Wall time of each stage (ms).
struct SceneTiming {
  double support_plane = 0.0;
  double clusters = 0.0;
  double features = 0.0;  ///< normals, voxel labels and descriptors of every cluster
  double classify = 0.0;
  double fit = 0.0;
  double total = 0.0;
};

struct SceneResult {
  /// invalid_argument: bad parameters, or a width x height that does not hold the points (nothing
  /// analysed); the support plane's status when there is none; ok otherwise (objects may be empty).
  Status status = Status::ok;
  SupportPlane support{};
  std::vector<SceneObject> objects;  ///< largest cluster first
  SceneTiming timing{};
  /// The normals' neighbours came from the image grid (see SceneParams::grid_normals).
  bool normals_on_grid = false;
  /// The frame was analysed as organized: its width x height was given and its points sit on a
  /// pinhole grid of it (SceneParams::layout_max_slack), so the grid's clusters and normals apply.
  bool organized = false;
  /// ok; invalid_argument when a width x height was given (their product the point count) whose
  /// grid the points do not sit on (a transposed frame, a wrong width): the frame was analysed as
  /// an unorganized cloud instead (organized false), with the same stages.
  Status layout = Status::ok;
};

/// Analyse one table-top frame. `width` x `height` is the image grid of an organized frame, their
/// product points.cols(); both 0 for an unorganized cloud. Any other shape (a product other than
/// the point count, one of them 0, a negative one) is invalid_argument, and nothing is analysed:
/// the Pipeline's rule, which calls this.
template <class Scalar>
SceneResult analyze_table_top(PointSpan<Scalar> points, Index width, Index height, const SceneParams& params = {});

/// Working memory of analyze_table_top: every stage's scratch and intermediate results. Passed
/// frame after frame with the same SceneResult, the analysis allocates nothing once they have grown
/// to the largest frame (with params.tree native: see SceneParams::tree). Its contents are of no
/// use to the caller.
template <class Scalar>
struct SceneWorkspace {
  SupportPlaneWorkspace support;
  ClusterWorkspace<Scalar> cluster;
  Clusters clusters;
  std::vector<Vector3<Scalar>> above;  ///< an unorganized frame's points over the support
  NeighborIndex<Scalar> tree;                 ///< ... and their tree
  ClusterDescriber<Scalar> describer;
  std::vector<Vector3<Scalar>> local;  ///< one cluster's points
  ImageGrid<Scalar> grid;              ///< ... on an organized frame's image grid
  CarriedProjection projection;        ///< the last organized frame's pinhole fit (re-measured on the next)
  FitWorkspace fit;
  BoxWorkspace box;
  SphereFit sphere;
  CylinderFit cylinder, standing;
  BoxFit box_fit;
  Footprint footprint;
  FootprintWorkspace footprint_ws;
  std::vector<double> heights;
  std::vector<SceneObject> spare_objects;
};

/// Empties `out`: no support plane looked for, no objects, no time, `status`. The lists' memory
/// stays, in `out` or in `spare`.
void reset(SceneResult& out, std::vector<SceneObject>& spare, Status status = Status::ok);

/// The same analysis into `out` (its lists keep their capacity), with the memory in `ws`.
template <class Scalar>
void analyze_table_top(PointSpan<Scalar> points, Index width, Index height, const SceneParams& params,
                       SceneWorkspace<Scalar>& ws, SceneResult& out);

}  // namespace surfgrasp
