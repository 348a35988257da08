# SPDX-License-Identifier: MIT
# SPDX-FileCopyrightText: 2026 surfgrasp contributors
# The PCL peer times with its own clock and needs no Google Benchmark.
if(SURFGRASP_BENCH_WITH_PCL)
  add_subdirectory(peers)
endif()

# Instruction counts per stage under callgrind (scripts/callgrind_stages.sh), where valgrind's
# client-request header is installed (Debian's valgrind package).
find_path(SURFGRASP_CALLGRIND_INCLUDE valgrind/callgrind.h)
if(SURFGRASP_CALLGRIND_INCLUDE)
  add_executable(callgrind_stages callgrind_stages.cpp)
  target_link_libraries(callgrind_stages PRIVATE surfgrasp::sim)
  target_include_directories(callgrind_stages SYSTEM PRIVATE ${SURFGRASP_CALLGRIND_INCLUDE})
  target_compile_definitions(callgrind_stages PRIVATE SURFGRASP_SHARED_DATA_DIR="${PROJECT_SOURCE_DIR}/../shared/data")
endif()

find_package(benchmark QUIET)
if(NOT benchmark_FOUND)
  message(STATUS "surfgrasp: Google Benchmark not found, benches skipped")
  return()
endif()

add_executable(bench_features bench_features.cpp)
target_link_libraries(bench_features PRIVATE surfgrasp::sim benchmark::benchmark)

add_executable(bench_classify bench_classify.cpp)
target_link_libraries(bench_classify PRIVATE surfgrasp::sim benchmark::benchmark)

add_executable(bench_grasp bench_grasp.cpp)
target_link_libraries(bench_grasp PRIVATE surfgrasp::sim benchmark::benchmark)
target_compile_definitions(bench_grasp PRIVATE SURFGRASP_SHARED_DATA_DIR="${PROJECT_SOURCE_DIR}/../shared/data")

add_executable(bench_fit bench_fit.cpp)
target_link_libraries(bench_fit PRIVATE surfgrasp::sim benchmark::benchmark)
target_compile_definitions(bench_fit PRIVATE SURFGRASP_SHARED_DATA_DIR="${PROJECT_SOURCE_DIR}/../shared/data")

add_executable(bench_pipeline bench_pipeline.cpp)
target_link_libraries(bench_pipeline PRIVATE surfgrasp::sim benchmark::benchmark)
target_include_directories(bench_pipeline PRIVATE ${PROJECT_SOURCE_DIR}/tests)
target_compile_definitions(bench_pipeline PRIVATE SURFGRASP_SHARED_DATA_DIR="${PROJECT_SOURCE_DIR}/../shared/data"
  SURFGRASP_ALLOC_GUARD_WRAP_MALLOC)
# allocs_per_frame counts malloc (Eigen's) as well as operator new: see tests/support/alloc_guard.hpp.
target_link_options(bench_pipeline PRIVATE
  "LINKER:--wrap=malloc,--wrap=calloc,--wrap=realloc,--wrap=aligned_alloc,--wrap=posix_memalign")
