# SPDX-License-Identifier: MIT
# SPDX-FileCopyrightText: 2026 surfgrasp contributors
foreach(example rsd_accuracy pc_thresholds scene_accuracy autonomous_pick shared_control grasp_survey)
  add_executable(${example} ${example}.cpp)
  target_link_libraries(${example} PRIVATE surfgrasp::sim)
endforeach()

# Live capture, where the OpenNI2 adapter is built.
if(TARGET surfgrasp_openni2)
  add_executable(live_grasps live_grasps.cpp)
  target_link_libraries(live_grasps PRIVATE surfgrasp::openni2)
endif()
