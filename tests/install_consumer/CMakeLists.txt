# SPDX-License-Identifier: MIT
# SPDX-FileCopyrightText: 2026 surfgrasp contributors
# An outside project that uses an installed surfgrasp exactly as the README tells users to.
cmake_minimum_required(VERSION 3.21)
project(surfgrasp_consumer LANGUAGES CXX)
find_package(surfgrasp 0.1 CONFIG REQUIRED)
add_executable(consumer main.cpp)
target_link_libraries(consumer PRIVATE surfgrasp::surfgrasp)
