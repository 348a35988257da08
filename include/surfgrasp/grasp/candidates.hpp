// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: 2026 surfgrasp contributors
#pragma once

/// @file
/// Grasp candidates around a fitted primitive (Jain & Argall, Sec. V-B): grasps orthogonal to the
/// object's principal axis and its perpendiculars (docs/grasps.md).
///
/// A grasp is a gripper frame at the grasp point (between the fingertips): z = `approach` (the
/// direction in which the gripper moves onto the object; a top grasp's points down into the
/// table), x = `closing` (the direction in which the fingers close), y = z x x. `width` is the
/// opening the grasp needs (the object's extent along `closing` plus a clearance); `pregrasp` is
/// `standoff` back along the approach from where the fingers first touch.
///
///   box:      top grasps closing across each horizontal side that fits; side grasps onto each
///             side face the sensor sees, closing across the other horizontal side;
///   cylinder: standing: side grasps at `azimuths` around the axis (closing across the diameter),
///             a top grasp when the diameter fits, a pinch on the rim nearest the sensor when it
///             does not or the object is small; lying: top grasps at three places along the axis;
///   sphere:   a top grasp and side grasps at `azimuths`.

#include <array>
#include <cstdint>
#include <vector>

#include <Eigen/Geometry>

#include "surfgrasp/core/primitive.hpp"
#include "surfgrasp/core/types.hpp"

namespace surfgrasp {

enum class GraspType : std::uint8_t { top, side, pinch };

constexpr const char* to_string(GraspType t) noexcept {
  switch (t) {
    case GraspType::top: return "top";
    case GraspType::side: return "side";
    case GraspType::pinch: return "pinch";
  }
  return "unknown";
}

/// The gripper: a palm box behind the grasp point and two finger boxes (docs/grasps.md).
struct GripperModel {
  double max_width = 0.15;        ///< widest opening (m); set your gripper's
  double clearance = 0.02;        ///< added to the object's extent for the opening (m): 1 cm a side
  double finger_length = 0.06;    ///< from the palm to the fingertips (m)
  double finger_thickness = 0.015;
  double finger_breadth = 0.025;  ///< along y
  double palm_depth = 0.06;       ///< along z, behind the fingers' base
  double palm_width = 0.09;       ///< along x and y
  double grip_depth = 0.03;       ///< how far past the first contact the grasp point sits (m)
  double tip_past_grasp = 0.01;   ///< how far the fingertips reach past the grasp point (m)
  double pinch_width = 0.025;     ///< the opening of a rim pinch (m)
};

/// A box of the gripper in its frame (x closing, y across the fingers, z approach, origin the
/// grasp point): centre and half sizes (m).
struct GripperBox {
  Eigen::Vector3d center = Eigen::Vector3d::Zero();
  Eigen::Vector3d half = Eigen::Vector3d::Zero();
};

/// The palm and the two fingers of `m` opened to `width`, in the gripper frame: what the collision
/// test checks and what a scene file draws. The fingertips reach tip_past_grasp past the grasp point.
std::array<GripperBox, 3> gripper_boxes(const GripperModel& m, double width);

struct GraspParams {
  GripperModel gripper{};
  int azimuths = 8;          ///< side grasps around cylinders and spheres
  double standoff = 0.10;    ///< pre-grasp distance back along the approach (m)
  double small_radius = 0.025;  ///< cylinders thinner than this also get a pinch (m)
  /// A top grasp goes down no further than leaves its fingertips this far above the table (m),
  /// more than RankParams::table_margin: on a flat object the fingers close higher, not in the
  /// table. On an object lower than tip_past_grasp + table_clearance the grasp point stays above
  /// its top and the fingertips close on its sides; where not 2 mm of the object is left above
  /// the tips (objects under 1 cm), there is no top grasp.
  double table_clearance = 0.008;
  double low_height = 0.04;     ///< standing cylinders lower than this also get a rim pinch (m)
};

struct Grasp {
  GraspType type = GraspType::top;
  Index object = -1;  ///< the id of the object it grasps (grasp_candidates' `object`)
  Eigen::Vector3d position = Eigen::Vector3d::Zero();
  Eigen::Quaterniond orientation = Eigen::Quaterniond::Identity();
  Eigen::Vector3d approach = Eigen::Vector3d::UnitZ();
  Eigen::Vector3d closing = Eigen::Vector3d::UnitX();
  double width = 0.0;
  Eigen::Vector3d pregrasp = Eigen::Vector3d::Zero();
};

/// Append the candidates around `primitive`, the fit of object `object` (its id, copied into each
/// Grasp), to `out`. `up` is the support's normal; `viewpoint` the sensor (for the faces it sees).
/// Candidates wider than the gripper's max_width are left out. A standing cylinder spans from the
/// table to the object's top (as the scene fits it).
/// @return the number appended
int grasp_candidates(const Primitive& primitive, Index object, const Eigen::Vector3d& up,
                     const Eigen::Vector3d& viewpoint, const GraspParams& params, std::vector<Grasp>& out);

/// The gripper frame of a grasp as an isometry (z approach, x closing, origin the grasp point).
Eigen::Isometry3d grasp_frame(const Grasp& g);

}  // namespace surfgrasp
