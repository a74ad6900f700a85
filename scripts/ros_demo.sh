#!/usr/bin/env bash
# make demo: the small dig through ROS. roslaunch (starting its own master) runs soil_dem_node
# headless on config/scenes/small_dig.yaml with the demo trajectory publisher and rosbag
# recording, until 6 s of simulated time; then the dig summary is read back from the HDF5 log.
set -euo pipefail
export PATH=/usr/bin:/bin:$PATH
cd "$(dirname "$0")/.."
BUILD_DIR=${BUILD_DIR:-build}
OUT=${OUT:-out/demo}
mkdir -p "$OUT"
OUT=$(cd "$OUT" && pwd)
# catkin's setup scripts read unset variables.
set +u
# shellcheck disable=SC1091
source "$BUILD_DIR/devel/setup.bash"
set -u
export ROS_HOME=${ROS_HOME:-$OUT/ros_home}
# A master of its own on a free port, so that a running roscore is not disturbed.
port=$(/usr/bin/python3 -c 'import socket; s = socket.socket(); s.bind(("", 0)); print(s.getsockname()[1])')
export ROS_MASTER_URI=http://localhost:$port
rm -f "$OUT/dig.h5" "$OUT/dig.xmf" "$OUT/dig.bag"
# The interactive preset (docs/speed-accuracy.md): PRESET=accurate for the reference setting.
PRESET=${PRESET:-interactive}
echo "make demo: roslaunch soil_dem dig.launch demo:=true record:=true preset:=$PRESET (master $ROS_MASTER_URI, output $OUT)"
roslaunch -p "$port" soil_dem dig.launch demo:=true record:=true bag:="$OUT/dig.bag" preset:="$PRESET" \
  log_file:="$OUT/dig.h5" real_time_factor:=0 max_sim_time:=6.0 threads:="${THREADS:-0}" 2>&1 |
  grep -v "^\s*$" | tee "$OUT/roslaunch.log" | grep -E "soil_dem_node:|demo_trajectory:|ERROR|FATAL" || true
# rosbag record writes BAG.active until it is stopped; it is renamed when it closes.
for _ in $(seq 50); do [[ -f "$OUT/dig.bag" ]] && break; sleep 0.1; done
/usr/bin/python3 scripts/soil_dem_log.py "$OUT/dig.h5" --bag "$OUT/dig.bag"
