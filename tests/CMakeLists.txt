# SPDX-License-Identifier: MIT
# SPDX-FileCopyrightText: 2026 surfgrasp contributors
find_package(Catch2 3 QUIET)
if(NOT Catch2_FOUND)
  find_package(Catch2 2 REQUIRED)
endif()
include(Catch)

if(SURFGRASP_FIRMWARE)
  # Catch2 without exceptions: a failed REQUIRE ends the test executable (it cannot unwind).
  add_compile_definitions(CATCH_CONFIG_DISABLE_EXCEPTIONS)
endif()

set(SURFGRASP_SHARED_DATA_DIR "${PROJECT_SOURCE_DIR}/../shared/data" CACHE PATH
    "Folder of the real test clouds (where it is absent, the tests that read it report skipped)")
set(SURFGRASP_SHARED_MESH_DIR "${PROJECT_SOURCE_DIR}/../shared/meshes/gso" CACHE PATH
    "Folder of the scanned household meshes, Google Scanned Objects (CC BY 4.0), with labels.json")

# How a test reports what it could not run (support/skip.hpp): the executable exits with this code,
# which ctest shows as Skipped. Catch2 also fails a case that asserts nothing (-w NoAssertions).
set(SURFGRASP_SKIP_CODE 77)
set(SURFGRASP_CATCH_ARGS -w NoAssertions)
set(SURFGRASP_CATCH_PROPERTIES SKIP_RETURN_CODE ${SURFGRASP_SKIP_CODE})
if(SURFGRASP_REQUIRE_DATA)
  set(_require_data 1)
else()
  set(_require_data 0)
endif()

# ctest starts the costliest tests first. A fresh tree (CI's) has no timings yet, and the long
# script tests (each 15-100 s) are declared after the Catch2 cases: unmarked, they started last and
# ran alone on one core while the other idled (100 s of the sanitizer run). They carry this cost.
set(SURFGRASP_LONG_TEST_COST 1000)

# The shared Catch2 main, compiled once.
add_library(surfgrasp_test_main OBJECT support/catch_main.cpp)
target_link_libraries(surfgrasp_test_main PUBLIC Catch2::Catch2)
target_compile_features(surfgrasp_test_main PUBLIC cxx_std_17)  # clang's default is C++14
target_compile_definitions(surfgrasp_test_main PRIVATE SURFGRASP_REQUIRE_DATA=${_require_data})

# surfgrasp_add_test(NAME source...): one test executable per module.
function(surfgrasp_add_test name)
  add_executable(${name} ${ARGN} $<TARGET_OBJECTS:surfgrasp_test_main>)
  target_link_libraries(${name} PRIVATE surfgrasp::sim Catch2::Catch2)
  target_include_directories(${name} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  target_compile_definitions(${name} PRIVATE SURFGRASP_ENABLE_ASSERTS
    SURFGRASP_SHARED_DATA_DIR="${SURFGRASP_SHARED_DATA_DIR}" SURFGRASP_SHARED_MESH_DIR="${SURFGRASP_SHARED_MESH_DIR}"
    SURFGRASP_REQUIRE_DATA=${_require_data})
  target_compile_options(${name} PRIVATE -Wall -Wextra)
  set(spec "")
  if(CMAKE_CROSSCOMPILING)
    # Under qemu-user (Debian 12's 7.2) pthread_create never returns, even in a 10-line program:
    # the test cases that start threads ([threads]) run in the host builds only.
    set(spec TEST_SPEC "~[threads]")
  endif()
  catch_discover_tests(${name} TEST_PREFIX "${name}:" ${spec} EXTRA_ARGS ${SURFGRASP_CATCH_ARGS}
    PROPERTIES ${SURFGRASP_CATCH_PROPERTIES})
endfunction()

# surfgrasp_count_malloc(TARGET): the allocation counter of support/alloc_guard.hpp sees malloc,
# calloc, realloc and the aligned forms as well as operator new.
function(surfgrasp_count_malloc target)
  target_compile_definitions(${target} PRIVATE SURFGRASP_ALLOC_GUARD_WRAP_MALLOC)
  target_link_options(${target} PRIVATE
    "LINKER:--wrap=malloc,--wrap=calloc,--wrap=realloc,--wrap=aligned_alloc,--wrap=posix_memalign")
endfunction()

# surfgrasp_missing_peer(NAME WHY): a suite cannot be built because what it compares with is
# missing. With SURFGRASP_REQUIRE_PEERS configure stops here; otherwise the test `skipped:NAME`
# reports Skipped with the reason, so the absence shows in every ctest summary.
function(surfgrasp_missing_peer name why)
  if(SURFGRASP_REQUIRE_PEERS)
    message(FATAL_ERROR "surfgrasp: ${why} (SURFGRASP_REQUIRE_PEERS is ON)")
  endif()
  message(STATUS "surfgrasp: skipped: ${why}")
  add_test(NAME skipped:${name} COMMAND ${CMAKE_COMMAND} -E echo "skipped: ${why}")
  set_tests_properties(skipped:${name} PROPERTIES SKIP_REGULAR_EXPRESSION "skipped: ")
endfunction()

surfgrasp_add_test(test_kdtree core/test_kdtree.cpp core/test_image_grid.cpp)
surfgrasp_add_test(test_allocations core/test_allocations.cpp)
surfgrasp_add_test(test_normals features/test_normals.cpp core/test_smallest_eigen.cpp)
surfgrasp_add_test(test_rsd features/test_rsd.cpp)
surfgrasp_add_test(test_principal_curvature features/test_principal_curvature.cpp)
surfgrasp_add_test(test_parallel features/test_parallel.cpp)
surfgrasp_add_test(test_features_real_data features/test_real_data.cpp)
surfgrasp_add_test(test_clusters segment/test_euclidean_clusters.cpp segment/test_support_plane.cpp)
surfgrasp_add_test(test_sim sim/test_sim.cpp sim/test_objects.cpp sim/test_mesh.cpp)
surfgrasp_add_test(test_io io/test_pcd.cpp io/test_ply.cpp)
surfgrasp_add_test(test_labels labels/test_labels.cpp)
surfgrasp_add_test(test_mlp classify/test_mlp.cpp)
surfgrasp_add_test(test_fit fit/test_primitives.cpp fit/test_box.cpp fit/test_msac.cpp fit/test_footprint.cpp)
surfgrasp_add_test(test_scene scene/test_table_top.cpp)
surfgrasp_add_test(test_capture capture/test_depth_image.cpp)
surfgrasp_add_test(test_pipeline test_pipeline.cpp)
surfgrasp_add_test(test_helpers test_helpers.cpp)
surfgrasp_add_test(test_scene_ply test_scene_ply.cpp)
surfgrasp_add_test(test_simd simd/test_plane_kernels.cpp)
surfgrasp_add_test(test_grasp grasp/test_kinematics.cpp grasp/test_grasps.cpp grasp/test_intent.cpp)
# The golden scenes (tests/golden/scenes.txt, rewritten by scripts/regen-golden.sh), checked by
# every build: the x86 and the aarch64 figures against the same file.
surfgrasp_add_test(test_golden golden/test_golden.cpp)
target_compile_definitions(test_golden PRIVATE SURFGRASP_GOLDEN_DIR="${CMAKE_CURRENT_SOURCE_DIR}/golden")
# The executables with an "allocates nothing" test count malloc too (Eigen's), not only operator
# new: see support/alloc_guard.hpp, whose allocation_counter_control() each such test checks.
foreach(t test_allocations test_mlp test_capture test_pipeline test_grasp)
  surfgrasp_count_malloc(${t})
endforeach()

if(SURFGRASP_FIRMWARE)
  # What the profile promises, read off the compiled library: no throw, catch or unwinding
  # personality, no RTTI, no iostreams, no nanoflann.
  # The pass expression proves nm read the library's symbols (an empty listing would pass the rest).
  add_test(NAME firmware:library_symbols COMMAND ${CMAKE_NM} -C $<TARGET_FILE:surfgrasp>)
  set_tests_properties(firmware:library_symbols PROPERTIES
    PASS_REGULAR_EXPRESSION "surfgrasp::analyze_table_top<float>"
    FAIL_REGULAR_EXPRESSION "__cxa_throw|__cxa_begin_catch|__gxx_personality|typeinfo for|std::basic_(i|o|io|if|of)stream|std::ios_base::Init|nanoflann")
endif()

# The suites that need a peer belong to the host builds: the firmware profile has no exceptions,
# no OpenNI2 adapter and no PCL by design, so there they are not built and not reported.
if(SURFGRASP_FIRMWARE)
  message(STATUS "surfgrasp: the OpenNI2, KDL and PCL suites are not part of the firmware profile")
else()
  # The OpenNI2 adapter, end to end through OpenNI2 with a synthetic driver.
  if(TARGET surfgrasp_openni2)
    add_subdirectory(capture/openni2)
  elseif(SURFGRASP_WITH_OPENNI2)
    surfgrasp_missing_peer(openni2 "OpenNI2 (libopenni2-dev) not found: the capture adapter and its suite are not built")
  endif()

  # Orocos KDL as a peer of the arm kinematics.
  find_package(orocos_kdl QUIET)
  if(orocos_kdl_FOUND)
    surfgrasp_add_test(test_kdl_parity grasp/test_kdl_parity.cpp)
    target_include_directories(test_kdl_parity SYSTEM PRIVATE ${orocos_kdl_INCLUDE_DIRS})
    target_link_libraries(test_kdl_parity PRIVATE ${orocos_kdl_LIBRARIES})
  else()
    surfgrasp_missing_peer(kdl "Orocos KDL (liborocos-kdl-dev) not found: the kinematics parity test is not built")
  endif()

  # PCL 1.13 as the peer of every stage (tests/pcl).
  if(SURFGRASP_TEST_WITH_PCL)
    add_subdirectory(pcl)
  elseif(SURFGRASP_REQUIRE_PEERS)
    message(FATAL_ERROR "surfgrasp: SURFGRASP_TEST_WITH_PCL is OFF (SURFGRASP_REQUIRE_PEERS is ON)")
  endif()
endif()

# The module arrows of docs/architecture.md, on the sources (one tree checks them: the release one).
find_package(Python3 COMPONENTS Interpreter)
if(Python3_FOUND AND NOT CMAKE_CROSSCOMPILING AND NOT SURFGRASP_SANITIZE)
  add_test(NAME architecture:arrows
           COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/architecture/check_arrows.py ${PROJECT_SOURCE_DIR})
  # No function in src/ or include/ longer than 100 lines (docs/architecture.md), and the checker
  # finds the functions it measures (its own test).
  add_test(NAME architecture:lengths
           COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/architecture/check_lengths.py ${PROJECT_SOURCE_DIR})
  add_test(NAME architecture:lengths:self
           COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/architecture/test_check_lengths.py)
  # Every installed front header on its own, portable C++17, with g++ and with clang
  # (-Wall -Wextra -pedantic -Werror; about 20 s each on two cores).
  find_program(SURFGRASP_CLANGXX NAMES clang++ clang++-14)
  set(_header_compilers ${CMAKE_CXX_COMPILER})
  if(SURFGRASP_CLANGXX)
    list(APPEND _header_compilers ${SURFGRASP_CLANGXX})
  else()
    surfgrasp_missing_peer(architecture_headers_clang "clang++ not found: headers not checked with clang")
  endif()
  foreach(cxx ${_header_compilers})
    get_filename_component(_cxx_name ${cxx} NAME)
    add_test(NAME architecture:headers:${_cxx_name}
             COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/architecture/check_headers.py ${PROJECT_SOURCE_DIR}
                     ${cxx} "-I$<JOIN:$<TARGET_PROPERTY:Eigen3::Eigen,INTERFACE_INCLUDE_DIRECTORIES>,;-I>"
                     -I${PROJECT_BINARY_DIR}/include
             COMMAND_EXPAND_LISTS)
    set_tests_properties(architecture:headers:${_cxx_name} PROPERTIES COST ${SURFGRASP_LONG_TEST_COST})
  endforeach()
endif()

if(SURFGRASP_BUILD_CLI)
  # The command-line contract, end to end (JSON keys, CSV rows, exit codes).
  # The Python tests report absent data as support/shared_data.py says (exit 77: Skipped).
  find_package(Python3 COMPONENTS Interpreter)
  if(Python3_FOUND)
    set(data_flags "")
    if(SURFGRASP_REQUIRE_DATA)
      set(data_flags --require-data)
    endif()
    add_test(NAME cli:contract
             COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/cli/test_cli.py
                     $<TARGET_FILE:surfgrasp_cli> ${SURFGRASP_SHARED_DATA_DIR} ${data_flags})
    # The command line on hostile input (tests/robustness).
    set(hostile_flags ${data_flags})
    if(SURFGRASP_SANITIZE)
      list(APPEND hostile_flags --sanitized)
    endif()
    add_test(NAME cli:hostile_input
             COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/robustness/test_cli_hostile.py
                     $<TARGET_FILE:surfgrasp_cli> ${SURFGRASP_SHARED_DATA_DIR} ${hostile_flags})
    set_tests_properties(cli:contract cli:hostile_input PROPERTIES SKIP_RETURN_CODE ${SURFGRASP_SKIP_CODE}
                         COST ${SURFGRASP_LONG_TEST_COST})
    # The shipped weights and docs/classification.md come from `surfgrasp train` (~1 min): checked
    # in the release build only.
    if(NOT SURFGRASP_SANITIZE)
      add_test(NAME models:reproduce
               COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/cli/check_models.py
                       $<TARGET_FILE:surfgrasp_cli> ${PROJECT_SOURCE_DIR}/models ${PROJECT_SOURCE_DIR}/docs
                       ${SURFGRASP_SHARED_MESH_DIR} ${data_flags})
      set_tests_properties(models:reproduce PROPERTIES TIMEOUT 1800 SKIP_RETURN_CODE ${SURFGRASP_SKIP_CODE}
                           COST ${SURFGRASP_LONG_TEST_COST})
    endif()
  else()
    surfgrasp_missing_peer(python3 "Python 3 not found: the command-line contract and the model check do not run")
  endif()
endif()


# The Python package (tests/python, pytest): its answers against the CLI's on the same files, the
# copies it does not make, bad input, two Pipelines on two threads.
if(SURFGRASP_PYTHON_BUILT AND SURFGRASP_BUILD_CLI)
  execute_process(COMMAND ${SURFGRASP_PYTHON_EXECUTABLE} -c "import numpy, pytest"
                  RESULT_VARIABLE python_modules OUTPUT_QUIET ERROR_QUIET)
  if(python_modules EQUAL 0)
    add_test(NAME python:pytest
             COMMAND ${SURFGRASP_PYTHON_EXECUTABLE} -m pytest -q -p no:cacheprovider ${CMAKE_CURRENT_SOURCE_DIR}/python)
    set_tests_properties(python:pytest PROPERTIES COST ${SURFGRASP_LONG_TEST_COST} ENVIRONMENT
      "PYTHONPATH=${PROJECT_BINARY_DIR}/python;SURFGRASP_CLI=$<TARGET_FILE:surfgrasp_cli>;SURFGRASP_SHARED_DATA_DIR=${SURFGRASP_SHARED_DATA_DIR};SURFGRASP_REQUIRE_DATA=$<BOOL:${SURFGRASP_REQUIRE_DATA}>;SURFGRASP_REQUIRE_PEERS=$<BOOL:${SURFGRASP_REQUIRE_PEERS}>")
  else()
    surfgrasp_missing_peer(python_pytest "numpy or pytest (python3-numpy, python3-pytest) not found: the Python tests do not run")
  endif()
elseif(SURFGRASP_PYTHON AND NOT SURFGRASP_SANITIZE AND NOT CMAKE_CROSSCOMPILING)
  surfgrasp_missing_peer(python_package "the Python package was not built: its tests do not run")
endif()

# Hostile and unconventional input (tests/robustness): each finding of issue 28 as a test.
# The first-frame test runs the test binary again as a fresh process: not under qemu-user, which
# cannot start another aarch64 program without binfmt (and whose fault counts are its own).
set(first_frame_test robustness/test_first_frame.cpp)
if(CMAKE_CROSSCOMPILING)
  set(first_frame_test "")
  message(STATUS "surfgrasp: the first-frame page-fault test runs in native builds only")
endif()
surfgrasp_add_test(test_robustness robustness/test_no_return.cpp robustness/test_degenerate.cpp
  robustness/test_hostile_files.cpp robustness/test_hostile_values.cpp
  robustness/test_duplicates.cpp robustness/test_conventions.cpp ${first_frame_test})
