// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: 2026 surfgrasp contributors
#pragma once
// Internal: the implicit shapes' geometry, in the shape's own frame.
#include "surfgrasp/sim/shapes.hpp"

namespace surfgrasp::sim::detail {
double implicit_distance(const Shape& s, const Eigen::Vector3d& p);
Eigen::Vector3d implicit_normal(const Shape& s, const Eigen::Vector3d& p);
double implicit_bounding_radius(const Shape& s);
bool implicit_intersect(const Shape& s, const Eigen::Vector3d& o, const Eigen::Vector3d& d, double t_min,
                        double& t, Eigen::Vector3d& n);
void implicit_sample(const Shape& s, Rng& rng, Eigen::Vector3d& p, Eigen::Vector3d& n);
}  // namespace surfgrasp::sim::detail
