#!/usr/bin/env bash
# Installs every Debian package that liuw's build, tests, demo and ROS node need.
# Idempotent: packages already present are skipped by apt-get. Run as root (or with sudo).
set -euo pipefail

PKGS=(
  build-essential cmake pkg-config git ccache
  libsqlite3-dev libzstd-dev liblz4-dev zlib1g-dev
  libeigen3-dev libyaml-cpp-dev libcli11-dev libtbb-dev
  libgtest-dev libgmock-dev libbenchmark-dev
  librosbag-storage-dev libroscpp-dev libsensor-msgs-dev libnav-msgs-dev libgeometry-msgs-dev
  libstd-msgs-dev libdiagnostic-msgs-dev libtf2-ros-dev libtf2-msgs-dev libvisualization-msgs-dev
  ros-core-dev librosbag-dev python3-rosbag python3-roslaunch python3-rosmaster catkin
  python3-numpy python3-matplotlib python3-yaml
  libstd-srvs-dev python3-std-srvs rviz xvfb imagemagick python3-pil
  clang libclang-rt-14-dev
)

missing=()
for p in "${PKGS[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -eq 0 ]; then
  echo "install-deps: all ${#PKGS[@]} packages present"
  exit 0
fi
SUDO=""
[ "$(id -u)" -ne 0 ] && SUDO="sudo"
echo "install-deps: installing ${missing[*]}"
export DEBIAN_FRONTEND=noninteractive
$SUDO apt-get update -q
$SUDO apt-get install -y -q --no-install-recommends "${missing[@]}"
