# SPDX-License-Identifier: MIT
# SPDX-FileCopyrightText: 2026 surfgrasp contributors
# libFuzzer targets for the parsers (clang only: the `fuzz` preset).
if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  message(FATAL_ERROR "SURFGRASP_BUILD_FUZZERS needs clang (use the fuzz preset)")
endif()
# Only the parsers, instrumented: the rest of the library is not linked, so the fuzz build
# compiles seven files instead of all of them (`cmake --build --preset fuzz --target fuzzers`).
add_library(surfgrasp_parsers STATIC
  ${PROJECT_SOURCE_DIR}/src/io/cloud.cpp
  ${PROJECT_SOURCE_DIR}/src/io/pcd.cpp
  ${PROJECT_SOURCE_DIR}/src/io/ply.cpp
  ${PROJECT_SOURCE_DIR}/src/classify/model_io.cpp
  ${PROJECT_SOURCE_DIR}/src/sim/mesh.cpp
  ${PROJECT_SOURCE_DIR}/src/sim/bvh.cpp
  ${PROJECT_BINARY_DIR}/generated/builtin_models.cpp)
target_link_libraries(surfgrasp_parsers PUBLIC surfgrasp_headers PRIVATE liblzf::liblzf)
add_custom_target(fuzzers)
foreach(format pcd ply model obj)
  add_executable(fuzz_${format} fuzz_${format}.cpp)
  target_link_libraries(fuzz_${format} PRIVATE surfgrasp_parsers)
  add_dependencies(fuzzers fuzz_${format})
  target_compile_options(fuzz_${format} PRIVATE -fsanitize=fuzzer,address,undefined)
  target_link_options(fuzz_${format} PRIVATE -fsanitize=fuzzer,address,undefined)
endforeach()
