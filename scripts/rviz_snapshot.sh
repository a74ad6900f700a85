#!/usr/bin/env bash
# rviz_snapshot.sh - a screenshot of the dig in rviz without a display: starts Xvfb, runs
# `roslaunch soil_dem dig.launch demo:=true rviz:=true` (its own master, real time factor as fast
# as possible) until the dig has reached SIM_TIME seconds of simulated time, grabs the screen with
# ImageMagick's `import` and stops everything.
#
#   scripts/rviz_snapshot.sh [OUT.png=docs/img/rviz_dig.png] [SIM_TIME=4.3]
#
# Needs rviz, xvfb and imagemagick: `scripts/setup.sh --view` installs them (not needed for CI).
set -euo pipefail
export PATH=/usr/bin:/bin:$PATH
cd "$(dirname "$0")/.."
out=${1:-docs/img/rviz_dig.png}
sim_time=${2:-4.3}
BUILD_DIR=${BUILD_DIR:-build}
for tool in rviz Xvfb import; do
  command -v "$tool" > /dev/null || { echo "rviz_snapshot.sh: $tool is missing: run scripts/setup.sh --view" >&2; exit 1; }
done
mkdir -p "$(dirname "$out")"
work=$(mktemp -d)
set +u
# shellcheck disable=SC1091
source "$BUILD_DIR/devel/setup.bash"
set -u
export ROS_HOME=$work/ros_home
port=$(/usr/bin/python3 -c 'import socket; s = socket.socket(); s.bind(("", 0)); print(s.getsockname()[1])')
export ROS_MASTER_URI=http://localhost:$port
display=:$((90 + RANDOM % 100))
Xvfb "$display" -screen 0 1400x900x24 -nolisten tcp > "$work/xvfb.log" 2>&1 &
xvfb=$!
launch=
cleanup() {
  [[ -n $launch ]] && kill -INT "$launch" 2> /dev/null && wait "$launch" 2> /dev/null
  kill "$xvfb" 2> /dev/null || true
  rm -rf "$work"
}
trap cleanup EXIT
export DISPLAY=$display
# Software OpenGL: rviz's OGRE runs on Mesa's llvmpipe under Xvfb.
export LIBGL_ALWAYS_SOFTWARE=1
sleep 1
roslaunch -p "$port" soil_dem dig.launch demo:=true rviz:=true real_time_factor:=0 \
  max_sim_time:=$((${sim_time%.*} + 2)) > "$work/roslaunch.log" 2>&1 &
launch=$!
# Wait for the dig to reach sim_time (the node logs "t = ... s" every 2 s of wall time), at most
# 10 minutes; /clock is read with rostopic.
deadline=$((SECONDS + 600))
while ((SECONDS < deadline)); do
  t=$(timeout 5 rostopic echo -n 1 /clock/clock/secs 2> /dev/null | head -1 || true)
  [[ -n $t && $t != --- && $t -ge ${sim_time%.*} ]] && break
  kill -0 "$launch" 2> /dev/null || { echo "rviz_snapshot.sh: roslaunch ended early:" >&2; tail -20 "$work/roslaunch.log" >&2; exit 1; }
  sleep 1
done
# Let rviz draw the latest cloud and wrench.
sleep 3
import -window root "$out"
echo "rviz_snapshot.sh: wrote $out (simulated time >= ${sim_time%.*} s)"
