# SPDX-License-Identifier: MIT
# SPDX-FileCopyrightText: 2026 surfgrasp contributors
# Cross build for 32-bit ARM Linux, hard float (Debian: g++-arm-linux-gnueabihf; qemu-arm).
#   cmake -S . -B build/armhf -DCMAKE_TOOLCHAIN_FILE=cmake/toolchains/armhf-linux-gnueabihf.cmake
set(CMAKE_SYSTEM_NAME Linux)
set(CMAKE_SYSTEM_PROCESSOR armv7-a)
set(SURFGRASP_CROSS_TRIPLE arm-linux-gnueabihf)
# GCC's notes that the ARM parameter-passing ABI of some types changed in GCC 7.1: about mixing
# objects built before and after it, which a from-source build does not do.
set(CMAKE_CXX_FLAGS_INIT "-Wno-psabi")
include(${CMAKE_CURRENT_LIST_DIR}/debian-cross.cmake)
