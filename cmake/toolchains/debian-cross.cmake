# SPDX-License-Identifier: MIT
# SPDX-FileCopyrightText: 2026 surfgrasp contributors
# What the Debian cross toolchains share; included by the per-target files, which set
# CMAKE_SYSTEM_PROCESSOR and SURFGRASP_CROSS_TRIPLE first.
#
# - Compilers: ${triple}-gcc / -g++ (apt: g++-${triple with dashes}).
# - Libraries of the target: Debian multiarch, /usr/lib/${triple} (apt: liblzf-dev:arm64 etc.
#   after `dpkg --add-architecture`); the target's libc in /usr/${triple}.
# - Header-only dependencies (Eigen, Catch2) and their CMake packages are shared with the host:
#   the find-root mode lets packages and headers come from /usr too.
# - Tests run through qemu-user (no binfmt needed): CMAKE_CROSSCOMPILING_EMULATOR makes ctest
#   and catch_discover_tests prefix every test command with it.
set(CMAKE_C_COMPILER ${SURFGRASP_CROSS_TRIPLE}-gcc)
set(CMAKE_CXX_COMPILER ${SURFGRASP_CROSS_TRIPLE}-g++)
set(CMAKE_LIBRARY_ARCHITECTURE ${SURFGRASP_CROSS_TRIPLE})
set(CMAKE_FIND_ROOT_PATH /usr/${SURFGRASP_CROSS_TRIPLE})
set(CMAKE_FIND_ROOT_PATH_MODE_PROGRAM NEVER)
set(CMAKE_FIND_ROOT_PATH_MODE_LIBRARY BOTH)
set(CMAKE_FIND_ROOT_PATH_MODE_INCLUDE BOTH)
set(CMAKE_FIND_ROOT_PATH_MODE_PACKAGE BOTH)
string(REGEX REPLACE "^arm$|^armv7-a$" "arm" _surfgrasp_qemu_arch "${CMAKE_SYSTEM_PROCESSOR}")
find_program(SURFGRASP_QEMU qemu-${_surfgrasp_qemu_arch})
if(SURFGRASP_QEMU)
  set(CMAKE_CROSSCOMPILING_EMULATOR ${SURFGRASP_QEMU};-L;/usr/${SURFGRASP_CROSS_TRIPLE})
endif()
