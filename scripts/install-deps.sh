#!/usr/bin/env bash
# SPDX-License-Identifier: MIT
# SPDX-FileCopyrightText: 2026 surfgrasp contributors
# Installs the Debian 12 packages surfgrasp builds and tests with (idempotent; needs root or sudo).
# SURFGRASP_WITH_PCL=0 skips libpcl-dev (the optional PCL parity tests and bench/vs_pcl).
# SURFGRASP_CROSS=0 skips the aarch64 and armhf cross toolchains, qemu-user and liblzf-dev:arm64 /
# :armhf (Debian multiarch: the arm64 and armhf architectures are added to dpkg for them) of the
# firmware profile's cross tests.
set -euo pipefail
packages=(build-essential cmake ninja-build pkg-config python3
          libeigen3-dev libnanoflann-dev liblzf-dev
          catch2 libbenchmark-dev libcli11-dev nlohmann-json3-dev libstb-dev
          clang-14 libclang-rt-14-dev liborocos-kdl-dev libopenni2-dev
          python3-dev pybind11-dev python3-numpy python3-pytest python3-open3d python3-distributed python3-tqdm
          colcon python3-colcon-cmake python3-colcon-ros doxygen)
if [ "${SURFGRASP_WITH_PCL:-1}" != 0 ]; then packages+=(libpcl-dev); fi
if [ "${SURFGRASP_CROSS:-1}" != 0 ]; then
  packages+=(g++-aarch64-linux-gnu g++-arm-linux-gnueabihf qemu-user liblzf-dev:arm64 liblzf-dev:armhf)
fi

missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -eq 0 ]; then
  echo "install-deps: all ${#packages[@]} packages present"
  exit 0
fi
sudo_cmd=()
if [ "$(id -u)" != 0 ]; then sudo_cmd=(sudo); fi
echo "install-deps: installing ${missing[*]}"
for arch in arm64 armhf; do
  if [[ " ${missing[*]} " == *":$arch "* ]] && ! dpkg --print-foreign-architectures | grep -qx $arch; then
    "${sudo_cmd[@]}" dpkg --add-architecture $arch
  fi
done
"${sudo_cmd[@]}" apt-get update -qq
# Without the packages' recommendations (180 of 742 on a bare Debian 12, 110 MB: scipy, pandas,
# matplotlib, GTK, Mesa drivers, colcon's shell extensions): nothing here uses them. colcon's
# package.xml reader (python3-colcon-ros) is named above.
DEBIAN_FRONTEND=noninteractive "${sudo_cmd[@]}" apt-get install -y -qq --no-install-recommends "${missing[@]}"
