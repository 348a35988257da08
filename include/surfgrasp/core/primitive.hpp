// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: 2026 surfgrasp contributors
#pragma once

/// @file
/// The primitives every stage shares (Jain & Argall, Sec. IV-V): the support's plane, and the three
/// shapes an object is classified into and fitted as, each with its pose, as plain values; a
/// `Primitive` holds one of the three.

#include <cstdint>
#include <string_view>
#include <variant>

#include <Eigen/Core>

namespace surfgrasp {

enum class PrimitiveClass : std::uint8_t { box = 0, cylinder = 1, sphere = 2 };
inline constexpr int kPrimitiveClassCount = 3;

constexpr const char* to_string(PrimitiveClass c) noexcept {
  switch (c) {
    case PrimitiveClass::box: return "box";
    case PrimitiveClass::cylinder: return "cylinder";
    case PrimitiveClass::sphere: return "sphere";
  }
  return "unknown";
}

/// Parse "box" / "cylinder" / "sphere"; false for anything else.
constexpr bool parse_primitive_class(std::string_view s, PrimitiveClass& out) noexcept {
  for (int c = 0; c < kPrimitiveClassCount; ++c)
    if (s == to_string(static_cast<PrimitiveClass>(c))) {
      out = static_cast<PrimitiveClass>(c);
      return true;
    }
  return false;
}

/// n . p + d = 0 with |n| = 1.
struct Plane {
  Eigen::Vector3d normal = Eigen::Vector3d::UnitZ();
  double d = 0.0;
};

struct Sphere {
  Eigen::Vector3d center = Eigen::Vector3d::Zero();
  double radius = 0.0;
};

/// A cylinder: the axis through `point` along unit `axis`, and `radius`. `center` +- `height` / 2
/// along the axis is the object's extent, one meaning with two measurements: a free fit measures
/// its side's inliers (the longest run without a gap, so that stray inliers far along the surface
/// do not stretch it); a cylinder standing on a support spans from the plane to the object's top
/// (stand_on_support in fit/primitives.hpp, which the scene and fit_primitive apply), since its
/// foot is cut with the table and its top rim holds few side inliers.
struct Cylinder {
  Eigen::Vector3d point = Eigen::Vector3d::Zero();
  Eigen::Vector3d axis = Eigen::Vector3d::UnitZ();
  double radius = 0.0;
  Eigen::Vector3d center = Eigen::Vector3d::Zero();
  double height = 0.0;
};

/// An oriented box: the middle, the axes as columns (0: the longer horizontal side, 1: the shorter
/// one, 2: up, right-handed) and the full side lengths along them.
struct Box {
  Eigen::Vector3d center = Eigen::Vector3d::Zero();
  Eigen::Matrix3d axes = Eigen::Matrix3d::Identity();
  Eigen::Vector3d extents = Eigen::Vector3d::Zero();
};

/// A fitted object: a box, a cylinder or a sphere.
using Primitive = std::variant<Box, Cylinder, Sphere>;

/// The class of the primitive `p` holds.
inline PrimitiveClass class_of(const Primitive& p) noexcept { return static_cast<PrimitiveClass>(p.index()); }

}  // namespace surfgrasp
