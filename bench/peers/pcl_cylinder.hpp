// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: 2026 surfgrasp contributors
#pragma once
// PCL's cylinder from points and normals, as the side-by-side peers run it.

#include <pcl/ModelCoefficients.h>
#include <pcl/PointIndices.h>
#include <pcl/point_cloud.h>
#include <pcl/point_types.h>
#include <pcl/sample_consensus/method_types.h>
#include <pcl/sample_consensus/model_types.h>
#include <pcl/segmentation/sac_segmentation.h>

namespace surfgrasp::peer {

/// SACSegmentationFromNormals with a cylinder model: RANSAC, 10000 iterations, normal distance
/// weight 0.1, coefficients optimised; `threshold` and the radius limits as given.
inline void pcl_cylinder(const pcl::PointCloud<pcl::PointXYZ>::ConstPtr& points,
                         const pcl::PointCloud<pcl::Normal>::ConstPtr& normals, double threshold, double r_min,
                         double r_max, pcl::PointIndices& inliers, pcl::ModelCoefficients& coef) {
  pcl::SACSegmentationFromNormals<pcl::PointXYZ, pcl::Normal> seg;
  seg.setOptimizeCoefficients(true);
  seg.setModelType(pcl::SACMODEL_CYLINDER);
  seg.setMethodType(pcl::SAC_RANSAC);
  seg.setNormalDistanceWeight(0.1);
  seg.setMaxIterations(10000);
  seg.setDistanceThreshold(threshold);
  seg.setRadiusLimits(r_min, r_max);
  seg.setInputCloud(points);
  seg.setInputNormals(normals);
  seg.segment(inliers, coef);
}

}  // namespace surfgrasp::peer
