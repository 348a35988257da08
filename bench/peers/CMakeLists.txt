# SPDX-License-Identifier: MIT
# SPDX-FileCopyrightText: 2026 surfgrasp contributors
# bench/vs_pcl: PCL 1.13 and surfgrasp stage by stage in one process (SURFGRASP_BENCH_WITH_PCL).
# PCL's CMake config needs the C language and MPI looked up first (REFERENCE.md).
enable_language(C)
find_package(MPI QUIET)
find_package(PCL 1.13 REQUIRED COMPONENTS common kdtree search features segmentation filters sample_consensus surface)

add_executable(vs_pcl vs_pcl.cpp)
# bench/ for bench_common.hpp (the seeded clouds every bench shares).
target_include_directories(vs_pcl PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/..)
# No -march: Debian's PCL is generic x86-64, and mixing ABIs breaks Eigen's aligned allocation.
target_link_libraries(vs_pcl PRIVATE surfgrasp::sim ${PCL_LIBRARIES})
# The real clouds (milk.pcd, the mug scene): the tests' cache variable when they are configured,
# else the same default; `vs_pcl --data DIR` overrides it at run time.
if(DEFINED SURFGRASP_SHARED_DATA_DIR)
  set(_vs_pcl_data "${SURFGRASP_SHARED_DATA_DIR}")
else()
  set(_vs_pcl_data "${PROJECT_SOURCE_DIR}/../shared/data")
endif()
target_compile_definitions(vs_pcl PRIVATE SURFGRASP_SHARED_DATA_DIR="${_vs_pcl_data}")
target_compile_options(vs_pcl PRIVATE -Wall -Wextra)

add_executable(grsd_vs_pcl grsd_vs_pcl.cpp)
target_include_directories(grsd_vs_pcl PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/..)
target_link_libraries(grsd_vs_pcl PRIVATE surfgrasp::sim ${PCL_LIBRARIES})
target_compile_definitions(grsd_vs_pcl PRIVATE SURFGRASP_SHARED_DATA_DIR="${_vs_pcl_data}")
target_compile_options(grsd_vs_pcl PRIVATE -Wall -Wextra)

add_executable(fit_vs_pcl fit_vs_pcl.cpp)
target_include_directories(fit_vs_pcl PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/..)
target_link_libraries(fit_vs_pcl PRIVATE surfgrasp::sim ${PCL_LIBRARIES})
target_compile_definitions(fit_vs_pcl PRIVATE SURFGRASP_SHARED_DATA_DIR="${_vs_pcl_data}")
target_compile_options(fit_vs_pcl PRIVATE -Wall -Wextra)

add_executable(pipeline_vs_pcl pipeline_vs_pcl.cpp)
target_include_directories(pipeline_vs_pcl PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/..)
target_link_libraries(pipeline_vs_pcl PRIVATE surfgrasp::sim ${PCL_LIBRARIES})
target_compile_definitions(pipeline_vs_pcl PRIVATE SURFGRASP_SHARED_DATA_DIR="${_vs_pcl_data}")
target_compile_options(pipeline_vs_pcl PRIVATE -Wall -Wextra)
