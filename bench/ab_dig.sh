#!/usr/bin/env bash
# ab_dig.sh - interleaved A/B wall time of the small dig through the CLI, for showing what a change
# to the dig's per-step work (tool pass, fill, outputs) buys on a noisy shared machine: runs A and
# B alternately and prints each run's wall time (the summary's, without start-up), then the
# medians and their B/A ratio.
#
#   bench/ab_dig.sh BASE_BIN BRANCH_BIN [PAIRS=3] [THREADS=2] [DURATION_S=3.0]
#
# BIN is a soil_dem binary (or a wrapper setting LD_LIBRARY_PATH for a copied build).
set -euo pipefail
a=${1:?base soil_dem binary}
b=${2:?branch soil_dem binary}
pairs=${3:-3}
threads=${4:-2}
duration=${5:-3.0}
here=$(cd "$(dirname "$0")/.." && pwd)
work=$(mktemp -d)
for k in $(seq 1 "$pairs"); do
  for who in A B; do
    bin=$a
    [ "$who" = B ] && bin=$b
    "$bin" run "$here/config/scenes/small_dig.yaml" --threads "$threads" \
      --set simulation.duration="$duration" --out "$work/$who" > "$work/$who.log" 2>&1
    wall=$(sed -n 's/^ *wall time *\([0-9.]*\) s.*/\1/p' "$work/$who.log")
    echo "$who threads=$threads wall_s=$wall" | tee -a "$work/times"
  done
done
/usr/bin/python3 - "$work/times" <<'PY'
import statistics as st, sys
rows = [l.split() for l in open(sys.argv[1])]
t = {w: [float(r[2].split("=")[1]) for r in rows if r[0] == w] for w in "AB"}
ma, mb = st.median(t["A"]), st.median(t["B"])
print(f"median wall A {ma:.2f} s, B {mb:.2f} s, B/A {mb / ma:.3f}")
PY
rm -rf "$work"
