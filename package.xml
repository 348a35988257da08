<?xml version="1.0"?>
<!-- SPDX-License-Identifier: MIT -->
<!-- SPDX-FileCopyrightText: 2026 surfgrasp contributors -->
<!-- A plain CMake package for colcon and the ROS 2 tools (docs/ros.md): colcon build finds it in a
     workspace, and its users' find_package(surfgrasp) finds its install. -->
<package format="3">
  <name>surfgrasp</name>
  <version>0.1.0</version>
  <description>Surface geometry of point clouds for grasping: normals, RSD, curvatures, voxel labels,
    GRSD/GPCSD, the box/cylinder/sphere classifier, table-top scenes, primitive fits and ranked grasps.</description>
  <maintainer email="surfgrasp@users.noreply.github.com">surfgrasp contributors</maintainer>
  <license>MIT</license>

  <buildtool_depend>cmake</buildtool_depend>
  <depend>eigen</depend>
  <depend>nanoflann</depend>
  <depend>liblzf-dev</depend>
  <build_depend>nlohmann-json-dev</build_depend>
  <build_depend>libcli11-dev</build_depend>
  <build_depend>stb</build_depend>
  <build_depend>pybind11-dev</build_depend>
  <exec_depend>python3-numpy</exec_depend>
  <test_depend>catch2</test_depend>
  <test_depend>python3-pytest</test_depend>

  <export>
    <build_type>cmake</build_type>
  </export>
</package>
