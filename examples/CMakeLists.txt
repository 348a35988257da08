# SPDX-License-Identifier: MIT
# SPDX-FileCopyrightText: 2026 surfgrasp contributors
foreach(example rsd_accuracy pc_thresholds scene_accuracy autonomous_pick shared_control grasp_survey classify_cluster)
  add_executable(${example} ${example}.cpp)
  target_link_libraries(${example} PRIVATE surfgrasp::sim)
endforeach()

# Live capture, where the OpenNI2 adapter is built.
if(TARGET surfgrasp_openni2)
  add_executable(live_grasps live_grasps.cpp)
  target_link_libraries(live_grasps PRIVATE surfgrasp::openni2)
endif()

# The example users copy first runs in the suite: its simulated can is a cylinder of about 37 mm.
add_test(NAME examples:classify_cluster COMMAND classify_cluster)
set_tests_properties(examples:classify_cluster PROPERTIES PASS_REGULAR_EXPRESSION "cylinder: radius 3[0-9]\\.[0-9] mm")
