# SPDX-License-Identifier: MIT
# SPDX-FileCopyrightText: 2026 surfgrasp contributors
add_executable(rsd_accuracy rsd_accuracy.cpp)
target_link_libraries(rsd_accuracy PRIVATE surfgrasp::surfgrasp)
add_executable(pc_thresholds pc_thresholds.cpp)
target_link_libraries(pc_thresholds PRIVATE surfgrasp::surfgrasp)
add_executable(scene_accuracy scene_accuracy.cpp)
target_link_libraries(scene_accuracy PRIVATE surfgrasp::surfgrasp)
add_executable(autonomous_pick autonomous_pick.cpp)
target_link_libraries(autonomous_pick PRIVATE surfgrasp::surfgrasp)
add_executable(shared_control shared_control.cpp)
target_link_libraries(shared_control PRIVATE surfgrasp::surfgrasp)
add_executable(grasp_survey grasp_survey.cpp)
target_link_libraries(grasp_survey PRIVATE surfgrasp::surfgrasp)
