# SPDX-License-Identifier: MIT
# SPDX-FileCopyrightText: 2026 surfgrasp contributors
# An outside project that uses an installed surfgrasp exactly as the README tells users to.
cmake_minimum_required(VERSION 3.21)
project(surfgrasp_consumer LANGUAGES CXX)
option(CONSUMER_WITH_OPENNI2 "Also use the openni2 component (it must be installed)" OFF)
if(CONSUMER_WITH_OPENNI2)
  find_package(surfgrasp 0.1 CONFIG REQUIRED COMPONENTS openni2)
else()
  find_package(surfgrasp 0.1 CONFIG REQUIRED)
endif()
add_executable(consumer main.cpp)
target_link_libraries(consumer PRIVATE surfgrasp::surfgrasp surfgrasp::sim)
if(CONSUMER_WITH_OPENNI2)
  add_executable(consumer_openni2 openni2.cpp)
  target_link_libraries(consumer_openni2 PRIVATE surfgrasp::openni2)
endif()
# Installed too, so that a colcon workspace (docs/ros.md) puts it in its install/bin.
install(TARGETS consumer RUNTIME DESTINATION bin)
if(CONSUMER_WITH_OPENNI2)
  install(TARGETS consumer_openni2 RUNTIME DESTINATION bin)
endif()
