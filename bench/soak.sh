#!/usr/bin/env bash
# Soak benchmark (issue 15 section 4; docs/stability.md#memory; not in CI): a long run writing
# HDF5 frames with contacts, its resident set size (VmRSS from /proc/PID/status) sampled at fixed
# wall-clock intervals, to tell a bounded cache from growth. Prints one line per sample and, at
# the end, the RSS of each quarter of the run; the run "settles" when the largest RSS of the last
# quarter is within 10 % of the largest of the second quarter.
#
#   bash bench/soak.sh                       # CLI, settle scene (10,000 spheres), 1 hour
#   MODE=node bash bench/soak.sh             # soil_dem_node through dig.launch (needs ROS)
#   SECONDS_TOTAL=600 SAMPLE=5 bash bench/soak.sh
#
# Environment: MODE (cli | node), SECONDS_TOTAL (wall seconds, default 3600), SAMPLE (seconds
# between samples, default 10), FRAME_INTERVAL (simulated seconds between frames, default 0.02),
# THREADS (default 1), SCENE (CLI: default config/scenes/settle.yaml), OUT (working folder,
# default a new folder under /tmp), BIN (the CLI, default build/bin/soil_dem), LAUNCH_PREFIX (node:
# a tool to run soil_dem_node under, e.g. heaptrack, to find what grows).
set -euo pipefail

here="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
MODE="${MODE:-cli}"
SECONDS_TOTAL="${SECONDS_TOTAL:-3600}"
SAMPLE="${SAMPLE:-10}"
FRAME_INTERVAL="${FRAME_INTERVAL:-0.02}"
THREADS="${THREADS:-1}"
SCENE="${SCENE:-$here/config/scenes/settle.yaml}"
OUT="${OUT:-$(mktemp -d /tmp/soil_dem_soak.XXXXXX)}"
BIN="${BIN:-$here/build/bin/soil_dem}"
mkdir -p "$OUT"
samples="$OUT/rss.csv"

case "$MODE" in
  cli)
    # The settle scene's own duration is 0.44 s of simulated time; the soak needs a run that does
    # not end before the wall-clock budget: a long duration, frames (with contacts) often.
    "$BIN" run "$SCENE" --out "$OUT" --threads "$THREADS" \
      --set simulation.duration=1000 \
      --set "outputs.frames={file: frames.h5, interval: $FRAME_INTERVAL, contacts: true, compression: 4}" \
      >"$OUT/run.log" 2>&1 &
    pid=$!
    ;;
  node)
    command -v roslaunch >/dev/null || { echo "MODE=node needs a ROS environment (roslaunch)" >&2; exit 1; }
    roslaunch soil_dem dig.launch demo:=true real_time_factor:=0 threads:="$THREADS" \
      log_file:="$OUT/dig.h5" launch_prefix:="${LAUNCH_PREFIX:-}" >"$OUT/run.log" 2>&1 &
    launch_pid=$!
    pid=""
    for _ in $(seq 1 120); do
      pid="$(pgrep -n -f soil_dem_node -P "$launch_pid" 2>/dev/null || true)"
      [ -z "$pid" ] && pid="$(pgrep -n soil_dem_node 2>/dev/null || true)"
      [ -n "$pid" ] && break
      sleep 1
    done
    [ -n "$pid" ] || { echo "soil_dem_node did not start; see $OUT/run.log" >&2; exit 1; }
    ;;
  *)
    echo "MODE must be cli or node" >&2
    exit 1
    ;;
esac

echo "wall_s,rss_kB,frames_file_bytes" >"$samples"
start=$(date +%s)
while kill -0 "$pid" 2>/dev/null; do
  now=$(( $(date +%s) - start ))
  rss=$(awk '/^VmRSS:/ {print $2}' "/proc/$pid/status" 2>/dev/null || echo "")
  size=$(stat -c %s "$OUT"/*.h5 2>/dev/null | head -1 || echo 0)
  [ -n "$rss" ] && echo "$now,$rss,${size:-0}" | tee -a "$samples"
  [ "$now" -ge "$SECONDS_TOTAL" ] && break
  sleep "$SAMPLE"
done
# SIGTERM, not SIGINT: a non-interactive shell starts background jobs with SIGINT ignored.
if kill -0 "$pid" 2>/dev/null; then
  if [ "$MODE" = node ]; then kill -TERM "$launch_pid" 2>/dev/null || true; else kill -TERM "$pid" 2>/dev/null || true; fi
  wait 2>/dev/null || true
fi

python3 - "$samples" <<'EOF'
import csv, sys
rows = [(float(r["wall_s"]), float(r["rss_kB"])) for r in csv.DictReader(open(sys.argv[1]))]
if len(rows) < 8:
    sys.exit("too few samples (%d) to judge" % len(rows))
q = len(rows) // 4
parts = [rows[k * q:(k + 1) * q] for k in range(3)] + [rows[3 * q:]]
for k, p in enumerate(parts):
    print("quarter %d: %6.0f-%6.0f s, RSS %.1f-%.1f MB" % (k + 1, p[0][0], p[-1][0],
          min(r for _, r in p) / 1024, max(r for _, r in p) / 1024))
second, last = max(r for _, r in parts[1]), max(r for _, r in parts[3])
print("last quarter's peak / second quarter's peak: %.3f (%s)" %
      (last / second, "settled within 10 %" if last <= 1.10 * second else "still growing"))
EOF
echo "samples: $samples; run log: $OUT/run.log"
