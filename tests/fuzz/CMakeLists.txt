# SPDX-License-Identifier: MIT
# SPDX-FileCopyrightText: 2026 surfgrasp contributors
# libFuzzer targets for the parsers (clang only: the `fuzz` preset).
if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  message(FATAL_ERROR "SURFGRASP_BUILD_FUZZERS needs clang (use the fuzz preset)")
endif()
foreach(format pcd ply model)
  add_executable(fuzz_${format} fuzz_${format}.cpp)
  target_link_libraries(fuzz_${format} PRIVATE surfgrasp::surfgrasp)
  target_compile_options(fuzz_${format} PRIVATE -fsanitize=fuzzer,address,undefined)
  target_link_options(fuzz_${format} PRIVATE -fsanitize=fuzzer,address,undefined)
endforeach()
