#!/usr/bin/env bash
# setup.sh - installs the Debian packages needed to build, test and run soil_dem.
# Idempotent and quick when everything is present: apt-get runs only for missing packages.
# Runs as root (CI) or through sudo when that is available.
#   scripts/setup.sh          what build, test and demo need
#   scripts/setup.sh --view   also rviz, Xvfb and ImageMagick (scripts/rviz_snapshot.sh); not CI
set -euo pipefail
export PATH=/usr/bin:/bin:$PATH
export DEBIAN_FRONTEND=noninteractive

PACKAGES=(
  build-essential cmake catkin
  ros-core-dev libroscpp-dev libtf2-ros-dev liburdf-dev
  libtrajectory-msgs-dev libgeometry-msgs-dev libvisualization-msgs-dev libsensor-msgs-dev
  librostest-dev python3-rostest librosbag-dev ros-message-generation
  libstd-srvs-dev libdiagnostic-msgs-dev libros-rosgraph-msgs-dev libroslib-dev ros-message-runtime
  ros-robot-state-publisher python3-rosbag python3-roslaunch python3-rostopic python3-rospy
  libhdf5-dev libeigen3-dev libyaml-cpp-dev libkdl-parser-dev libassimp-dev
  liburdfdom-dev liborocos-kdl-dev libconsole-bridge-dev
  libgtest-dev libgmock-dev libbenchmark-dev
  python3-h5py python3-numpy python3-yaml python3-matplotlib
  libnlopt-dev python3-distributed
  time
)
VIEW_PACKAGES=(rviz xvfb imagemagick)
if [[ ${1:-} == --view ]]; then
  PACKAGES+=("${VIEW_PACKAGES[@]}")
elif [[ $# -gt 0 ]]; then
  echo "usage: scripts/setup.sh [--view]" >&2
  exit 1
fi

missing_packages() {   # one dpkg-query for all packages; unknown ones print nothing
  local installed
  installed=$(dpkg-query -W -f='${Package} ${Status}\n' "${PACKAGES[@]}" 2>/dev/null |
              awk '$2 == "install" && $3 == "ok" && $4 == "installed" {print $1}' || true)
  local p
  for p in "${PACKAGES[@]}"; do
    grep -qxF -- "$p" <<< "$installed" || printf '%s\n' "$p"
  done
}

mapfile -t missing < <(missing_packages)
if ((${#missing[@]} == 0)); then
  echo "setup.sh: all ${#PACKAGES[@]} packages are installed"
  exit 0
fi

if [[ $(id -u) -eq 0 ]]; then
  as_root=()
elif command -v sudo > /dev/null; then
  as_root=(sudo DEBIAN_FRONTEND=noninteractive)
else
  echo "setup.sh: missing packages (${missing[*]}), and neither root nor sudo is available" >&2
  exit 1
fi

echo "setup.sh: installing ${missing[*]}"
# Wait for the dpkg lock instead of failing when another apt-get is still running.
apt_opts=(-o DPkg::Lock::Timeout=1200)
"${as_root[@]}" apt-get "${apt_opts[@]}" update
"${as_root[@]}" apt-get "${apt_opts[@]}" install -y "${missing[@]}"

mapfile -t still_missing < <(missing_packages)
if ((${#still_missing[@]})); then
  echo "setup.sh: still missing after apt-get install: ${still_missing[*]}" >&2
  exit 1
fi
echo "setup.sh: done"
