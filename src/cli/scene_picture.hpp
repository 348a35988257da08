// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: 2026 surfgrasp contributors
// The picture of `surfgrasp scene --png`: the frame seen from a virtual pinhole that frames the
// table and the objects, points splatted with a z-buffer, clusters coloured by class, the fitted
// primitives as wireframes, labels, and the best grasps as arrows.
#pragma once

#include <string>
#include <vector>

#include "image.hpp"
#include "surfgrasp/grasp/ranking.hpp"
#include "surfgrasp/io/cloud.hpp"
#include "surfgrasp/scene/table_top.hpp"

namespace surfgrasp::cli {

/// Draw the analysed frame `pts` (camera frame) to a PNG at `path`; `colours` per point (may be
/// empty: grey), `grasps` ranked per object, `selected` the chosen object (-1: none). Throws a
/// CommandError when the file cannot be written.
void write_scene_png(const std::string& path, const Matrix3Xf& pts, const std::vector<Rgb>& colours,
                     const SceneResult& r, const std::vector<std::vector<RankedGrasp>>& grasps, int selected,
                     const std::string& title);

/// The packed rgb / rgba colours of a PCL cloud, one per point, or empty when it has none.
std::vector<Rgb> cloud_colours(const io::Cloud& cloud);

}  // namespace surfgrasp::cli
