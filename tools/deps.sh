#!/usr/bin/env bash
# Installs the Debian bookworm packages mavplan needs, if any is missing. Idempotent.
set -euo pipefail

PACKAGES=(
  build-essential cmake ninja-build ccache pkg-config
  libompl-dev libfcl-dev liboctomap-dev libpcl-dev libeigen3-dev libyaml-cpp-dev
  nlohmann-json3-dev libcli11-dev libboost-dev
  libgtest-dev libgmock-dev libbenchmark-dev
  ompl-demos python3   # ompl_benchmark_statistics: the bench's OMPL logs -> SQLite (test_bench)
  libembree-dev
  libbz2-dev bzip2
  clang libclang-rt-14-dev   # tools/fuzz.sh: the libFuzzer targets (tests/fuzz/)
  # ROS 1 (plugins/drone_ros, docs/ros.md): roscore/rostopic/rosbag, roscpp, messages, tf2, rosbag.
  ros-core libroscpp-dev libsensor-msgs-dev libnav-msgs-dev libgeometry-msgs-dev libstd-msgs-dev
  libvisualization-msgs-dev libstd-srvs-dev libtf2-ros-dev libtf2-geometry-msgs-dev librosbag-dev
  libpcl-conversions-dev python3-rosbag
  pluginlib-dev libclass-loader-dev librcpputils-dev   # what rosbag/bag.h includes
  python3-gencpp python3-genmsg   # dji_sdk service headers for mavplan_ros dji-bridge
  slurm-wlm munge   # mavplan bench --slurm: tools/slurm/local_cluster.sh and tests/test_slurm.cpp
)

missing=()
for p in "${PACKAGES[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -eq 0 ]; then
  echo "deps: all ${#PACKAGES[@]} packages present"
  exit 0
fi

SUDO=""
if [ "$(id -u)" -ne 0 ]; then
  command -v sudo >/dev/null || { echo "deps: need root or sudo to install: ${missing[*]}" >&2; exit 1; }
  SUDO=sudo
fi
echo "deps: installing ${missing[*]}"
export DEBIAN_FRONTEND=noninteractive
$SUDO apt-get update -qq
$SUDO apt-get install -y -qq "${missing[@]}"
