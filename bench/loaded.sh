#!/usr/bin/env bash
# loaded.sh - the settle bench on a machine shared with one other busy process (a robot's
# computer also runs controllers, rviz and rosbag): starts a competing single-thread load, then
# times `soil_dem bench settle` at 1 thread and at the default thread count alternately, each
# with the engine's default OpenMP wait policy (passive: core/openmp_policy.h) and with
# OMP_WAIT_POLICY=active (libgomp's spinning), and prints the medians and the ratios to 1 thread.
#
#   bench/loaded.sh [BIN=build/bin/soil_dem] [ROUNDS=5] [extra bench options...]
#
# The competing load is a busy loop (`yes > /dev/null`), stopped at the end however the script
# ends. On an idle machine run it as is; on a machine already loaded, the figures include that.
set -euo pipefail
bin=${1:-build/bin/soil_dem}
rounds=${2:-5}
shift $(( $# < 2 ? $# : 2 ))
opts=(--particles 5000 --steps 1500 --window 500 "$@")
yes > /dev/null &
load=$!
trap 'kill $load 2>/dev/null || true' EXIT
log=$(mktemp)
for r in $(seq 1 "$rounds"); do
  for cfg in "1 default" "0 default" "0 active"; do
    set -- $cfg
    threads=$1 policy=$2
    # `bench settle` runs 1 thread unless told; `soil_dem run` and the node default to OpenMP's
    # count, one per core: that is what "the default thread count" is here.
    targs=(--threads "$([ "$threads" = 1 ] && echo 1 || nproc)")
    if [ "$policy" = active ]; then
      out=$(OMP_WAIT_POLICY=active "$bin" bench settle "${targs[@]}" "${opts[@]}")
    else
      out=$(env -u OMP_WAIT_POLICY -u GOMP_SPINCOUNT "$bin" bench settle "${targs[@]}" "${opts[@]}")
    fi
    echo "req=$threads policy=$policy $out" | tee -a "$log"
  done
done
python3 - "$log" <<'PY'
import statistics as st, sys
rows = [l.split() for l in open(sys.argv[1])]
def get(r, k):
    for t in r:
        if t.startswith(k + "="):
            return float(t.split("=")[1])
groups = {}
for r in rows:
    groups.setdefault((r[0], r[1]), []).append(r)
base = {k: st.median(get(r, k) for r in groups[("req=1", "policy=default")]) for k in ["settle_s", "win_s"]}
for key, rs in groups.items():
    med = {k: st.median(get(r, k) for r in rs) for k in ["settle_s", "win_s"]}
    threads = get(rs[0], "threads")
    print(f"{key[0]:10s} {key[1]:15s} (ran {threads:.0f} threads) settle_s={med['settle_s']:.3f} "
          f"({med['settle_s'] / base['settle_s']:.2f}x 1 thread) win_s={med['win_s']:.3f} "
          f"({med['win_s'] / base['win_s']:.2f}x)")
PY
rm -f "$log"
