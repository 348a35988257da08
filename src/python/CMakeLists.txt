# SPDX-License-Identifier: MIT
# SPDX-FileCopyrightText: 2026 surfgrasp contributors
# The Python package: the compiled module surfgrasp._core (pybind11) beside the package's Python
# files (python/surfgrasp/), laid out in <build>/python/surfgrasp/ so that
# PYTHONPATH=<build>/python imports it, and installed under the prefix's site directory.
find_package(Python3 COMPONENTS Interpreter Development.Module)
if(Python3_FOUND)
  # pybind11's own search finds this interpreter.
  set(PYTHON_EXECUTABLE ${Python3_EXECUTABLE})
  find_package(pybind11 2.6 CONFIG QUIET)
endif()
set(SURFGRASP_PYTHON_BUILT OFF PARENT_SCOPE)
if(NOT pybind11_FOUND)
  set(why "pybind11 (pybind11-dev) or the Python headers (python3-dev) not found: the Python package is not built")
  if(SURFGRASP_REQUIRE_PEERS)
    message(FATAL_ERROR "surfgrasp: ${why} (SURFGRASP_REQUIRE_PEERS is ON)")
  endif()
  message(STATUS "surfgrasp: ${why}")
  return()
endif()

set(package_dir ${PROJECT_BINARY_DIR}/python/surfgrasp)
pybind11_add_module(surfgrasp_python MODULE
  module.cpp arrays.cpp bind_io.cpp bind_features.cpp bind_fit.cpp bind_pipeline.cpp results.cpp json_line.cpp)
target_link_libraries(surfgrasp_python PRIVATE surfgrasp::surfgrasp nlohmann_json::nlohmann_json)
target_compile_options(surfgrasp_python PRIVATE -Wall -Wextra)
set_target_properties(surfgrasp_python PROPERTIES OUTPUT_NAME _core LIBRARY_OUTPUT_DIRECTORY ${package_dir})

# The package's Python files, copied beside the module at build time (edits show up on rebuild).
file(GLOB py_sources CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/python/surfgrasp/*.py
     ${PROJECT_SOURCE_DIR}/python/surfgrasp/*.pyi ${PROJECT_SOURCE_DIR}/python/surfgrasp/py.typed)
set(copied)
foreach(src ${py_sources})
  get_filename_component(name ${src} NAME)
  add_custom_command(OUTPUT ${package_dir}/${name} COMMAND ${CMAKE_COMMAND} -E copy ${src} ${package_dir}/${name}
                     DEPENDS ${src} COMMENT "python/surfgrasp/${name}")
  list(APPEND copied ${package_dir}/${name})
endforeach()
add_custom_target(surfgrasp_python_files ALL DEPENDS ${copied})
add_dependencies(surfgrasp_python surfgrasp_python_files)

# Installed where this interpreter looks under the prefix (Debian: lib/python3.11/dist-packages,
# which /usr/local's python3 reads).
set(SURFGRASP_PYTHON_INSTALL_DIR
    "lib/python${Python3_VERSION_MAJOR}.${Python3_VERSION_MINOR}/dist-packages"
    CACHE STRING "Where the surfgrasp Python package goes, relative to the prefix")
if(SURFGRASP_INSTALL)
  install(TARGETS surfgrasp_python LIBRARY DESTINATION ${SURFGRASP_PYTHON_INSTALL_DIR}/surfgrasp)
  install(FILES ${py_sources} DESTINATION ${SURFGRASP_PYTHON_INSTALL_DIR}/surfgrasp)
endif()
set(SURFGRASP_PYTHON_BUILT ON PARENT_SCOPE)
set(SURFGRASP_PYTHON_EXECUTABLE ${Python3_EXECUTABLE} PARENT_SCOPE)
