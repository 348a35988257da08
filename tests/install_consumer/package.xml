<?xml version="1.0"?>
<!-- SPDX-License-Identifier: MIT -->
<!-- SPDX-FileCopyrightText: 2026 surfgrasp contributors -->
<!-- The outside project as a second package of a colcon workspace (scripts/test.sh builds one). -->
<package format="3">
  <name>surfgrasp_consumer</name>
  <version>0.1.0</version>
  <description>A project that finds an installed surfgrasp with find_package, as its users do.</description>
  <maintainer email="surfgrasp@users.noreply.github.com">surfgrasp contributors</maintainer>
  <license>MIT</license>
  <buildtool_depend>cmake</buildtool_depend>
  <depend>surfgrasp</depend>
  <export>
    <build_type>cmake</build_type>
  </export>
</package>
