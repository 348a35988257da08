# SPDX-License-Identifier: MIT
# SPDX-FileCopyrightText: 2026 surfgrasp contributors
cmake_minimum_required(VERSION 3.21)
project(surfgrasp VERSION 0.1.0 LANGUAGES CXX
        DESCRIPTION "Surface geometry of point clouds for grasping: normals, RSD, curvatures")

include(GNUInstallDirs)
include(CMakePackageConfigHelpers)

option(SURFGRASP_BUILD_TESTS "Build the Catch2 tests" ${PROJECT_IS_TOP_LEVEL})
option(SURFGRASP_BUILD_BENCH "Build the Google Benchmark benches" ${PROJECT_IS_TOP_LEVEL})
option(SURFGRASP_BUILD_EXAMPLES "Build the examples" ${PROJECT_IS_TOP_LEVEL})
option(SURFGRASP_BUILD_CLI "Build the surfgrasp command-line tool" ${PROJECT_IS_TOP_LEVEL})
option(SURFGRASP_BUILD_FUZZERS "Build the libFuzzer targets (needs clang)" OFF)
option(SURFGRASP_INSTALL "Generate the install target" ${PROJECT_IS_TOP_LEVEL})
option(SURFGRASP_TEST_WITH_PCL "Build the PCL parity tests (libpcl-dev; reported skipped where PCL is missing)"
       ${PROJECT_IS_TOP_LEVEL})
# CI turns both on: then nothing the tests compare with or read may be missing (tests/README.md).
option(SURFGRASP_REQUIRE_DATA "Tests whose ../shared/data file is absent fail instead of reporting skipped" OFF)
option(SURFGRASP_REQUIRE_PEERS
       "Configure fails when a peer the tests compare with (PCL, Orocos KDL, OpenNI2 and its OniFile driver, Python 3) is missing"
       OFF)
option(SURFGRASP_BENCH_WITH_PCL "Build bench/vs_pcl (needs libpcl-dev)" OFF)
option(SURFGRASP_SANITIZE "Build everything with AddressSanitizer + UBSan" OFF)
option(SURFGRASP_WITH_OPENNI2 "Build the OpenNI2 capture adapter where libopenni2-dev is found" ON)
option(SURFGRASP_PYTHON "Build the Python package surfgrasp (pybind11, numpy) where pybind11 is found" ${PROJECT_IS_TOP_LEVEL})
option(SURFGRASP_FIRMWARE
       "Firmware profile: the core and its tests with -fno-exceptions -fno-rtti, float only, the native kd-tree" OFF)

if(SURFGRASP_FIRMWARE)
  # The onboard-computer profile: nothing that needs exceptions or RTTI is built (the CLI, the
  # benches and examples, the OpenNI2 adapter, the fuzzers); nanoflann is replaced by the native
  # tree; the compiled stages exist for float alone.
  add_compile_options(-fno-exceptions -fno-rtti)
  foreach(opt SURFGRASP_BUILD_CLI SURFGRASP_BUILD_BENCH SURFGRASP_BUILD_EXAMPLES SURFGRASP_WITH_OPENNI2
              SURFGRASP_BUILD_FUZZERS SURFGRASP_TEST_WITH_PCL SURFGRASP_BENCH_WITH_PCL SURFGRASP_PYTHON)
    if(${opt})
      message(STATUS "surfgrasp: ${opt} is off in the firmware profile")
      set(${opt} OFF)
    endif()
  endforeach()
endif()

if(SURFGRASP_SANITIZE)
  # Applied to every target of this project (not exported): the sanitizer preset.
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=all)
  add_link_options(-fsanitize=address,undefined)
endif()

if(SURFGRASP_BUILD_FUZZERS)
  # Coverage instrumentation and sanitizers for the library code the fuzzers drive.
  add_compile_options(-fsanitize=fuzzer-no-link,address,undefined -fno-omit-frame-pointer)
  add_link_options(-fsanitize=address,undefined)
endif()

# Debian's interpreter, for which scripts/install-deps.sh installs numpy, pytest, Open3D and dask
# (a pyenv or venv python3 earlier on PATH has none of them); -DPython3_EXECUTABLE=... picks another.
if(PROJECT_IS_TOP_LEVEL AND NOT DEFINED Python3_EXECUTABLE AND EXISTS /usr/bin/python3)
  set(Python3_EXECUTABLE /usr/bin/python3 CACHE FILEPATH "The Python 3 interpreter of the tests and the package")
endif()

find_package(Eigen3 3.4 REQUIRED NO_MODULE)
if(NOT SURFGRASP_FIRMWARE)
  find_package(nanoflann REQUIRED)
endif()
# PCD binary_compressed: Debian's liblzf (a private dependency of the compiled library).
find_package(liblzf CONFIG REQUIRED)

# The same numbers on every machine for this project's own sources (the library, the tests, the
# tools): no fused multiply-add contraction (GCC contracts by default where the target has FMA,
# aarch64 among them; then RANSAC takes other paths than on x86-64). Not an interface option:
# consumers keep their own flags (docs/firmware.md says when to add it).
add_compile_options($<$<COMPILE_LANG_AND_ID:CXX,GNU,Clang>:-ffp-contract=off>)

# --- surfgrasp::headers: the header-only core -------------------------------------------------
add_library(surfgrasp_headers INTERFACE)
add_library(surfgrasp::headers ALIAS surfgrasp_headers)
set_target_properties(surfgrasp_headers PROPERTIES EXPORT_NAME headers)
target_include_directories(surfgrasp_headers INTERFACE
  $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/include>
  $<BUILD_INTERFACE:${PROJECT_BINARY_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_compile_features(surfgrasp_headers INTERFACE cxx_std_17)
# std::thread for the opt-in parallelism (core/parallel.hpp).
set(THREADS_PREFER_PTHREAD_FLAG ON)
find_package(Threads REQUIRED)
if(SURFGRASP_FIRMWARE)
  # Every user of the firmware build sees the same profile (the kd-tree's layout depends on it).
  target_compile_definitions(surfgrasp_headers INTERFACE SURFGRASP_FIRMWARE=1)
  target_link_libraries(surfgrasp_headers INTERFACE Eigen3::Eigen Threads::Threads)
else()
  target_link_libraries(surfgrasp_headers INTERFACE Eigen3::Eigen nanoflann::nanoflann Threads::Threads)
endif()

configure_file(cmake/version.hpp.in ${PROJECT_BINARY_DIR}/include/surfgrasp/version.hpp @ONLY)

# The shipped MLP weights, compiled in (an embedded user needs no file system).
file(READ ${PROJECT_SOURCE_DIR}/models/grsd.txt SURFGRASP_MODEL_GRSD)
file(READ ${PROJECT_SOURCE_DIR}/models/gpcsd.txt SURFGRASP_MODEL_GPCSD)
configure_file(cmake/builtin_models.cpp.in ${PROJECT_BINARY_DIR}/generated/builtin_models.cpp @ONLY)
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS
             ${PROJECT_SOURCE_DIR}/models/grsd.txt ${PROJECT_SOURCE_DIR}/models/gpcsd.txt)

# --- surfgrasp::surfgrasp: headers + the compiled parts ----------------------------------------
add_library(surfgrasp
  src/core/memory.cpp
  src/core/image_grid.cpp
  src/io/cloud.cpp
  src/io/pcd.cpp
  src/io/ply.cpp
  src/instantiate.cpp
  src/scene/table_top.cpp
  src/grasp/kinematics.cpp
  src/grasp/candidates.cpp
  src/grasp/ranking.cpp
  src/grasp/planner.cpp
  src/pipeline.cpp
  src/scene_grasps.cpp
  src/scene_ply.cpp
  src/capture/depth_image.cpp
  src/grasp/intent.cpp
  src/classify/model_io.cpp
  src/classify/train.cpp
  src/fit/primitives.cpp
  src/fit/box.cpp
  src/fit/footprint.cpp
  src/segment/support_plane.cpp
  src/simd/cpu.cpp
  src/simd/plane_kernels.cpp
  src/simd/cylinder_kernels.cpp
  src/simd/grid_kernels.cpp
  ${PROJECT_BINARY_DIR}/generated/builtin_models.cpp
  src/umbrella.cpp)
add_library(surfgrasp::surfgrasp ALIAS surfgrasp)
set_target_properties(surfgrasp PROPERTIES EXPORT_NAME surfgrasp POSITION_INDEPENDENT_CODE ON)
target_link_libraries(surfgrasp PUBLIC surfgrasp_headers PRIVATE liblzf::liblzf)
# Its users link the float and double templates of src/instantiate.cpp instead of compiling them.
target_compile_definitions(surfgrasp PUBLIC SURFGRASP_EXTERN_TEMPLATES=1)
target_compile_options(surfgrasp PRIVATE -Wall -Wextra -Wpedantic)

# --- surfgrasp::sim: the simulator (shapes, meshes, the Kinect v1 model, objects, scenes) ---------
# Test and training data, outside the core that firmware links.
add_library(surfgrasp_sim
  src/sim/kinect.cpp
  src/sim/shapes.cpp
  src/sim/implicit.cpp
  src/sim/mesh.cpp
  src/sim/bvh.cpp
  src/sim/scanned.cpp
  src/sim/objects.cpp
  src/sim/dataset.cpp
  src/sim/scenes.cpp
  src/sim/umbrella.cpp)
add_library(surfgrasp::sim ALIAS surfgrasp_sim)
# INSTALL_RPATH: a shared build's installed libraries find libsurfgrasp beside them.
set_target_properties(surfgrasp_sim PROPERTIES EXPORT_NAME sim POSITION_INDEPENDENT_CODE ON INSTALL_RPATH "$ORIGIN")
# labels.json of the scanned meshes: nlohmann's JSON, header-only, not part of the interface.
find_package(nlohmann_json 3 REQUIRED)
target_link_libraries(surfgrasp_sim PUBLIC surfgrasp PRIVATE $<BUILD_INTERFACE:nlohmann_json::nlohmann_json>)
target_compile_options(surfgrasp_sim PRIVATE -Wall -Wextra -Wpedantic)

# --- surfgrasp::openni2: the optional capture adapter (OpenNI2 has pkg-config, no CMake config) ----
if(SURFGRASP_WITH_OPENNI2)
  find_package(PkgConfig QUIET)
  if(PkgConfig_FOUND)
    pkg_check_modules(OpenNI2 QUIET IMPORTED_TARGET libopenni2)
  endif()
  if(OpenNI2_FOUND)
    add_library(surfgrasp_openni2 src/capture/openni2.cpp)
    add_library(surfgrasp::openni2 ALIAS surfgrasp_openni2)
    set_target_properties(surfgrasp_openni2 PROPERTIES EXPORT_NAME openni2 POSITION_INDEPENDENT_CODE ON
                                                       INSTALL_RPATH "$ORIGIN")
    target_link_libraries(surfgrasp_openni2 PUBLIC surfgrasp PRIVATE PkgConfig::OpenNI2)
    target_compile_options(surfgrasp_openni2 PRIVATE -Wall -Wextra)
    message(STATUS "surfgrasp: OpenNI2 ${OpenNI2_VERSION} found, building surfgrasp::openni2")
  else()
    message(STATUS "surfgrasp: OpenNI2 (pkg-config libopenni2) not found, surfgrasp::openni2 is not built")
  endif()
endif()

if(SURFGRASP_BUILD_CLI)
  add_subdirectory(src/cli)
endif()

# The Python package (docs/python.md): not in the sanitizer or fuzzer trees, whose instrumented
# libraries an uninstrumented interpreter cannot load.
if(SURFGRASP_PYTHON AND NOT SURFGRASP_SANITIZE AND NOT SURFGRASP_BUILD_FUZZERS AND NOT CMAKE_CROSSCOMPILING)
  add_subdirectory(src/python)
endif()

if(SURFGRASP_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()

if(SURFGRASP_BUILD_FUZZERS)
  add_subdirectory(tests/fuzz)
endif()

if(SURFGRASP_BUILD_BENCH)
  add_subdirectory(bench)
endif()

if(SURFGRASP_BUILD_EXAMPLES)
  add_subdirectory(examples)
endif()

# --- the API reference: `cmake --build --preset release --target docs` (docs/Doxyfile.in) --------
find_package(Doxygen QUIET)
if(DOXYGEN_FOUND AND PROJECT_IS_TOP_LEVEL)
  configure_file(docs/Doxyfile.in ${PROJECT_BINARY_DIR}/Doxyfile @ONLY)
  add_custom_target(docs
    COMMAND ${CMAKE_COMMAND} -E make_directory ${PROJECT_BINARY_DIR}/docs
    COMMAND ${DOXYGEN_EXECUTABLE} ${PROJECT_BINARY_DIR}/Doxyfile
    WORKING_DIRECTORY ${PROJECT_SOURCE_DIR}
    COMMENT "API reference: ${PROJECT_BINARY_DIR}/docs/html/index.html (a warning fails: docs/warnings.log)"
    VERBATIM)
endif()

# --- install + export ---------------------------------------------------------------------------
if(SURFGRASP_INSTALL)
  set(SURFGRASP_CMAKE_DIR ${CMAKE_INSTALL_LIBDIR}/cmake/surfgrasp)
  if(TARGET surfgrasp_openni2)
    install(DIRECTORY include/surfgrasp DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
  else()
    install(DIRECTORY include/surfgrasp DESTINATION ${CMAKE_INSTALL_INCLUDEDIR} PATTERN openni2.hpp EXCLUDE)
  endif()
  install(DIRECTORY models/ DESTINATION ${CMAKE_INSTALL_DATADIR}/surfgrasp/models)
  install(FILES ${PROJECT_BINARY_DIR}/include/surfgrasp/version.hpp
          DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/surfgrasp)
  install(TARGETS surfgrasp_headers surfgrasp surfgrasp_sim EXPORT surfgraspTargets
          ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
          LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR})
  install(EXPORT surfgraspTargets NAMESPACE surfgrasp:: DESTINATION ${SURFGRASP_CMAKE_DIR})
  if(TARGET surfgrasp_openni2)
    # The optional component: find_package(surfgrasp COMPONENTS openni2).
    install(TARGETS surfgrasp_openni2 EXPORT surfgraspOpenNI2Targets ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR})
    install(EXPORT surfgraspOpenNI2Targets NAMESPACE surfgrasp:: DESTINATION ${SURFGRASP_CMAKE_DIR})
  endif()
  if(SURFGRASP_FIRMWARE)
    set(SURFGRASP_FIRMWARE_BOOL TRUE)
    set(SURFGRASP_PC_REQUIRES_NANOFLANN "")
    set(SURFGRASP_PC_CFLAGS "-DSURFGRASP_FIRMWARE=1")
  else()
    set(SURFGRASP_FIRMWARE_BOOL FALSE)
    set(SURFGRASP_PC_REQUIRES_NANOFLANN "nanoflann")
    set(SURFGRASP_PC_CFLAGS "")
  endif()
  configure_package_config_file(cmake/surfgraspConfig.cmake.in
    ${PROJECT_BINARY_DIR}/surfgraspConfig.cmake INSTALL_DESTINATION ${SURFGRASP_CMAKE_DIR})
  # Compiled code inside: the version file stays architecture-dependent.
  write_basic_package_version_file(${PROJECT_BINARY_DIR}/surfgraspConfigVersion.cmake
    COMPATIBILITY SameMajorVersion)
  install(FILES ${PROJECT_BINARY_DIR}/surfgraspConfig.cmake
                ${PROJECT_BINARY_DIR}/surfgraspConfigVersion.cmake
          DESTINATION ${SURFGRASP_CMAKE_DIR})
  # surfgrasp.pc beside the CMake package. A static library needs its private liblzf at the
  # consumer's link: then it is a plain requirement.
  set(SURFGRASP_PC_DIR ${CMAKE_INSTALL_LIBDIR}/pkgconfig)
  file(RELATIVE_PATH SURFGRASP_PC_TO_PREFIX /prefix/${SURFGRASP_PC_DIR} /prefix)
  string(REGEX REPLACE "/$" "" SURFGRASP_PC_TO_PREFIX "${SURFGRASP_PC_TO_PREFIX}")
  if(BUILD_SHARED_LIBS)
    set(SURFGRASP_PC_REQUIRES_LZF "")
    set(SURFGRASP_PC_REQUIRES_PRIVATE "liblzf")
  else()
    set(SURFGRASP_PC_REQUIRES_LZF "liblzf")
    set(SURFGRASP_PC_REQUIRES_PRIVATE "")
  endif()
  configure_file(cmake/surfgrasp.pc.in ${PROJECT_BINARY_DIR}/surfgrasp.pc @ONLY)
  install(FILES ${PROJECT_BINARY_DIR}/surfgrasp.pc DESTINATION ${SURFGRASP_PC_DIR})
  configure_file(cmake/surfgrasp-sim.pc.in ${PROJECT_BINARY_DIR}/surfgrasp-sim.pc @ONLY)
  install(FILES ${PROJECT_BINARY_DIR}/surfgrasp-sim.pc DESTINATION ${SURFGRASP_PC_DIR})
  if(TARGET surfgrasp_openni2)
    configure_file(cmake/surfgrasp-openni2.pc.in ${PROJECT_BINARY_DIR}/surfgrasp-openni2.pc @ONLY)
    install(FILES ${PROJECT_BINARY_DIR}/surfgrasp-openni2.pc DESTINATION ${SURFGRASP_PC_DIR})
  endif()
  if(SURFGRASP_BUILD_CLI)
    install(TARGETS surfgrasp_cli RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
  endif()
endif()
