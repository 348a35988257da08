// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: 2026 surfgrasp contributors
#include "surfgrasp/grasp/candidates.hpp"

#include <algorithm>
#include <cmath>

namespace surfgrasp {
namespace {

constexpr double kMinTopRoom = 0.002;  // m of the object a top grasp's fingers need to close on

// A horizontal unit vector (orthogonal to `axis`) pointing from `at` towards `viewpoint`.
Eigen::Vector3d towards(const Eigen::Vector3d& viewpoint, const Eigen::Vector3d& at, const Eigen::Vector3d& axis) {
  Eigen::Vector3d v = viewpoint - at;
  v -= v.dot(axis) * axis;
  return v.norm() > 1e-9 ? Eigen::Vector3d(v.normalized()) : Eigen::Vector3d(axis.unitOrthogonal());
}

struct Builder {
  Index object;
  const GraspParams& prm;
  std::vector<Grasp>& out;
  int added = 0;

  // `contact`: where the gripper first meets the object along `approach`; `half_depth`: how
  // deep the object is from there (the grasp point goes grip_depth past the contact, at most that).
  void add(GraspType type, const Eigen::Vector3d& contact, const Eigen::Vector3d& approach, const Eigen::Vector3d& closing,
           double width, double half_depth) {
    add_at(type, contact, approach, closing, width, std::min(prm.gripper.grip_depth, std::max(0.0, half_depth)));
  }

  // A grasp from above onto a contact `height` above the table. It goes as deep as add() would,
  // but no further than leaves the fingertips table_clearance above the table; on an object
  // lower than the fingertips' reach the grasp point stays above its top and the fingertips
  // close on its sides. There is none where under 2 mm of the object is left above the tips.
  void add_top(GraspType type, const Eigen::Vector3d& contact, const Eigen::Vector3d& approach,
               const Eigen::Vector3d& closing, double width, double half_depth, double height) {
    if (height - prm.table_clearance < kMinTopRoom) return;
    const double deepest = height - prm.gripper.tip_past_grasp - prm.table_clearance;  // < 0: above the top
    add_at(type, contact, approach, closing, width,
           std::min({prm.gripper.grip_depth, std::max(0.0, half_depth), deepest}));
  }

  // The grasp point `depth` past `contact` along `approach` (negative: short of it).
  void add_at(GraspType type, const Eigen::Vector3d& contact, const Eigen::Vector3d& approach, Eigen::Vector3d closing,
              double width, double depth) {
    if (!(width > 0.0) || width > prm.gripper.max_width) return;
    const Eigen::Vector3d a = approach.normalized();
    closing -= closing.dot(a) * a;
    if (!(closing.norm() > 1e-9)) return;
    closing.normalize();
    Grasp g;
    g.type = type;
    g.object = object;
    g.approach = a;
    g.closing = closing;
    g.width = width;
    g.position = contact + depth * a;
    g.pregrasp = contact - prm.standoff * a;
    g.orientation = Eigen::Quaterniond(grasp_frame(g).linear()).normalized();
    out.push_back(g);
    ++added;
  }
};

// Height above the table of a side grasp on an object `height` tall: its middle, raised so that the
// palm (palm_width across) clears the table by 1 cm, but at most 1 cm below the object's top.
double side_height(const GraspParams& p, double height) {
  const double low = 0.5 * p.gripper.palm_width + 0.01;
  return std::min(std::max(0.5 * height, low), std::max(0.5 * height, height - 0.01));
}

}  // namespace

std::array<GripperBox, 3> gripper_boxes(const GripperModel& m, double width) {
  const double tip = m.tip_past_grasp;
  const double f0 = tip - m.finger_length;  // the fingers' base, where the palm's front is
  const double fx = 0.5 * width + 0.5 * m.finger_thickness;
  std::array<GripperBox, 3> b;
  b[0] = {Eigen::Vector3d(0, 0, f0 - 0.5 * m.palm_depth),
          Eigen::Vector3d(0.5 * m.palm_width, 0.5 * m.palm_width, 0.5 * m.palm_depth)};
  for (int s = 0; s < 2; ++s)
    b[static_cast<std::size_t>(1 + s)] = {Eigen::Vector3d(s ? fx : -fx, 0, 0.5 * (f0 + tip)),
                                          Eigen::Vector3d(0.5 * m.finger_thickness, 0.5 * m.finger_breadth,
                                                          0.5 * m.finger_length)};
  return b;
}

Eigen::Isometry3d grasp_frame(const Grasp& g) {
  Eigen::Matrix3d R;
  R.col(0) = g.closing;
  R.col(2) = g.approach;
  R.col(1) = g.approach.cross(g.closing);
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = R;
  T.translation() = g.position;
  return T;
}

int grasp_candidates(const Primitive& primitive, Index object, const Eigen::Vector3d& up_in,
                     const Eigen::Vector3d& viewpoint, const GraspParams& prm, std::vector<Grasp>& out) {
  if (!(up_in.norm() > 0.0) || prm.azimuths < 0) return 0;
  const Eigen::Vector3d up = up_in.normalized();
  Builder b{object, prm, out};
  const double clear = prm.gripper.clearance;
  switch (class_of(primitive)) {
    case PrimitiveClass::box: {
      const Box& x = *std::get_if<Box>(&primitive);
      const Eigen::Vector3d top = x.center + 0.5 * x.extents(2) * x.axes.col(2);
      // Top grasps, closing across either horizontal side.
      for (int k : {1, 0})
        b.add_top(GraspType::top, top, -x.axes.col(2), x.axes.col(k), x.extents(k) + clear, 0.5 * x.extents(2),
                  x.extents(2));
      // Side grasps onto the faces the sensor sees, closing across the other horizontal side.
      const double lift = side_height(prm, x.extents(2)) - 0.5 * x.extents(2);
      for (int k : {0, 1})
        for (const double s : {1.0, -1.0}) {
          const Eigen::Vector3d out_n = s * x.axes.col(k);
          const Eigen::Vector3d face = x.center + 0.5 * x.extents(k) * out_n + lift * x.axes.col(2);
          if (out_n.dot(viewpoint - face) <= 0.0) continue;
          b.add(GraspType::side, face, -out_n, x.axes.col(1 - k), x.extents(1 - k) + clear, 0.5 * x.extents(k));
        }
      break;
    }
    case PrimitiveClass::cylinder: {
      const Cylinder& c = *std::get_if<Cylinder>(&primitive);
      const double r = c.radius, h = c.height;
      const bool standing = std::abs(c.axis.dot(up)) > 0.7;
      if (standing) {
        const Eigen::Vector3d z = c.axis.dot(up) > 0.0 ? c.axis : Eigen::Vector3d(-c.axis);
        const Eigen::Vector3d e1 = towards(viewpoint, c.center, z), e2 = z.cross(e1);
        const Eigen::Vector3d at = c.center + (side_height(prm, h) - 0.5 * h) * z;
        for (int k = 0; k < prm.azimuths; ++k) {
          const double phi = 2.0 * constants::pi<double> * k / prm.azimuths;
          const Eigen::Vector3d d = std::cos(phi) * e1 + std::sin(phi) * e2;
          b.add(GraspType::side, at + r * d, -d, z.cross(d), 2.0 * r + clear, r);
        }
        const Eigen::Vector3d top = c.center + 0.5 * h * z;
        b.add_top(GraspType::top, top, -z, e2, 2.0 * r + clear, 0.5 * h, h);
        // A rim pinch where the whole cylinder is too wide or too thin, or too low for much of a
        // top grasp (a tuna can, a disc).
        if (2.0 * r + clear > prm.gripper.max_width || r < prm.small_radius || h < prm.low_height)
          b.add_top(GraspType::pinch, top + r * e1, -z, e1, prm.gripper.pinch_width, 0.5 * h, h);
      } else {
        // Lying: from above at three places along the axis, closing across it.
        const Eigen::Vector3d across = up.cross(c.axis);
        for (const double t : {0.0, -0.25, 0.25})
          b.add_top(GraspType::top, c.center + t * h * c.axis + r * up, -up, across, 2.0 * r + clear, r, 2.0 * r);
      }
      break;
    }
    case PrimitiveClass::sphere: {
      const Sphere& s = *std::get_if<Sphere>(&primitive);
      const Eigen::Vector3d e1 = towards(viewpoint, s.center, up), e2 = up.cross(e1);
      b.add_top(GraspType::top, s.center + s.radius * up, -up, e2, 2.0 * s.radius + clear, s.radius, 2.0 * s.radius);
      // From the side at the equator, or up to half a radius above it when the palm would
      // otherwise touch the table; the fingers then close on a chord.
      const double dh = std::clamp(side_height(prm, 2.0 * s.radius) - s.radius, 0.0, 0.5 * s.radius);
      const double chord = std::sqrt(s.radius * s.radius - dh * dh);
      for (int k = 0; k < prm.azimuths; ++k) {
        const double phi = 2.0 * constants::pi<double> * k / prm.azimuths;
        const Eigen::Vector3d d = std::cos(phi) * e1 + std::sin(phi) * e2;
        b.add(GraspType::side, s.center + dh * up + chord * d, -d, up.cross(d), 2.0 * chord + clear, chord);
      }
      break;
    }
  }
  return b.added;
}

}  // namespace surfgrasp
