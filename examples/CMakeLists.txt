# SPDX-License-Identifier: MIT
# SPDX-FileCopyrightText: 2026 surfgrasp contributors
foreach(example rsd_accuracy pc_thresholds scene_accuracy autonomous_pick shared_control grasp_survey)
  add_executable(${example} ${example}.cpp)
  target_link_libraries(${example} PRIVATE surfgrasp::surfgrasp)
endforeach()
