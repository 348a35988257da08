# SPDX-License-Identifier: MIT
# SPDX-FileCopyrightText: 2026 surfgrasp contributors
# OpenNI2 loads every `lib*.so.0` in the `OpenNI2/Drivers` folder beside the libOpenNI2.so.0 it was
# loaded as. The tests run with LD_LIBRARY_PATH on a private root holding a symlink to the system
# libOpenNI2 and a driver folder with only the synthetic driver: the system's USB drivers, which
# can crash on a machine without a camera, are never loaded. A second root adds Debian's OniFile
# driver, which plays `.oni` recordings, for the one test that plays one.
set(SURFGRASP_OPENNI2_ROOT ${CMAKE_CURRENT_BINARY_DIR}/openni2_root)
set(_root_file ${CMAKE_CURRENT_BINARY_DIR}/openni2_root_playback)
set(_drivers ${SURFGRASP_OPENNI2_ROOT}/OpenNI2/Drivers)
file(MAKE_DIRECTORY ${_drivers} ${_root_file}/OpenNI2/Drivers)
file(REMOVE ${_drivers}/libOniFile.so.0)  # only ever in the playback root

find_library(SURFGRASP_OPENNI2_LIBRARY OpenNI2 HINTS ${OpenNI2_LIBRARY_DIRS} REQUIRED)
get_filename_component(_openni2_real ${SURFGRASP_OPENNI2_LIBRARY} REALPATH)
get_filename_component(_openni2_dir ${_openni2_real} DIRECTORY)
foreach(_root ${SURFGRASP_OPENNI2_ROOT} ${_root_file})
  file(CREATE_LINK ${_openni2_real} ${_root}/libOpenNI2.so.0 SYMBOLIC)
endforeach()
file(CREATE_LINK ${_drivers}/libsurfgrasp_synthetic.so.0 ${_root_file}/OpenNI2/Drivers/libsurfgrasp_synthetic.so.0 SYMBOLIC)
set(_onifile ${_openni2_dir}/OpenNI2/Drivers/libOniFile.so.0)
if(EXISTS ${_onifile})
  file(CREATE_LINK ${_onifile} ${_root_file}/OpenNI2/Drivers/libOniFile.so.0 SYMBOLIC)
endif()

# The synthetic driver: a module OpenNI2 dlopens. It links the (position-independent) core for
# the simulated scenes and binds its own copy of it (-Bsymbolic).
add_library(surfgrasp_synthetic_oni MODULE synthetic_driver.cpp)
target_link_libraries(surfgrasp_synthetic_oni PRIVATE surfgrasp::sim PkgConfig::OpenNI2)
target_link_options(surfgrasp_synthetic_oni PRIVATE -Wl,-Bsymbolic)
set_target_properties(surfgrasp_synthetic_oni PROPERTIES
  OUTPUT_NAME surfgrasp_synthetic PREFIX lib SUFFIX .so.0 LIBRARY_OUTPUT_DIRECTORY ${_drivers})

add_executable(test_openni2 test_openni2.cpp $<TARGET_OBJECTS:surfgrasp_test_main>)
target_link_libraries(test_openni2 PRIVATE surfgrasp::openni2 Catch2::Catch2)
target_include_directories(test_openni2 PRIVATE ${PROJECT_SOURCE_DIR}/tests)
target_compile_definitions(test_openni2 PRIVATE SURFGRASP_ENABLE_ASSERTS SURFGRASP_OPENNI2_ROOT="${SURFGRASP_OPENNI2_ROOT}")
target_compile_options(test_openni2 PRIVATE -Wall -Wextra)
add_dependencies(test_openni2 surfgrasp_synthetic_oni)
surfgrasp_count_malloc(test_openni2)
catch_discover_tests(test_openni2 TEST_PREFIX "test_openni2:" TEST_SPEC "~[playback]" EXTRA_ARGS ${SURFGRASP_CATCH_ARGS}
  PROPERTIES ENVIRONMENT "LD_LIBRARY_PATH=${SURFGRASP_OPENNI2_ROOT}" RUN_SERIAL TRUE ${SURFGRASP_CATCH_PROPERTIES})
if(EXISTS ${_onifile})
  catch_discover_tests(test_openni2 TEST_PREFIX "test_openni2:" TEST_SPEC "[playback]" EXTRA_ARGS ${SURFGRASP_CATCH_ARGS}
    PROPERTIES ENVIRONMENT "LD_LIBRARY_PATH=${_root_file}" RUN_SERIAL TRUE ${SURFGRASP_CATCH_PROPERTIES})
else()
  surfgrasp_missing_peer(openni2_playback
    "OpenNI2's OniFile driver (${_onifile}) not found: recordings are not played back")
endif()

# examples/live_grasps on the synthetic device's simulated table top: live, recorded, played back.
if(SURFGRASP_BUILD_EXAMPLES)
  set(_scene "surfgrasp-synthetic://scene?seed=5")
  set(_oni ${CMAKE_CURRENT_BINARY_DIR}/live_grasps.oni)
  add_test(NAME examples:live_grasps
           COMMAND $<TARGET_FILE:live_grasps> --uri ${_scene} --frames 6 --record ${_oni})
  set_tests_properties(examples:live_grasps PROPERTIES
    ENVIRONMENT "LD_LIBRARY_PATH=${SURFGRASP_OPENNI2_ROOT}" RUN_SERIAL TRUE FIXTURES_SETUP live_grasps_recording
    PASS_REGULAR_EXPRESSION "4 objects \\(cylinder box cylinder sphere\\)  -> #[0-9]+ [a-z]+, [a-z]+ grasp")
  if(EXISTS ${_onifile})
    # OniFile leaks on shutdown (see test_openni2.cpp): no leak detection for the played-back run.
    add_test(NAME examples:live_grasps_playback COMMAND $<TARGET_FILE:live_grasps> --play ${_oni} --every-frame --frames 100)
    set_tests_properties(examples:live_grasps_playback PROPERTIES
      ENVIRONMENT "LD_LIBRARY_PATH=${_root_file};ASAN_OPTIONS=detect_leaks=0:abort_on_error=1"
      RUN_SERIAL TRUE FIXTURES_REQUIRED live_grasps_recording
      PASS_REGULAR_EXPRESSION "a recording.*4 objects .*frames/s processed")
  endif()
endif()
