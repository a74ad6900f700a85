#!/usr/bin/env bash
# ab_settle.sh - interleaved A/B timing of `soil_dem bench settle` at one thread, for showing that
# a change costs nothing on a noisy shared machine: runs A and B alternately, then prints the
# medians of the settle time, the window time and the process CPU time (user + sys) and their
# B/A ratios (ratio of medians and median of the per-pair ratios).
#
#   bench/ab_settle.sh BASE_BIN BRANCH_BIN [PAIRS=10] [extra bench options...]
#
# Build the base once in its own worktree, e.g.
#   git worktree add /tmp/base <commit> && cmake -S /tmp/base -B /tmp/base/build -DCMAKE_BUILD_TYPE=Release
#   cmake --build /tmp/base/build -j2
set -euo pipefail
a=${1:?base soil_dem binary}
b=${2:?branch soil_dem binary}
pairs=${3:-10}
shift $(( $# < 3 ? $# : 3 ))
export OMP_NUM_THREADS=1
log=$(mktemp)
for k in $(seq 1 "$pairs"); do
  for who in A B; do
    bin=$a
    [ "$who" = B ] && bin=$b
    out=$( { /usr/bin/time -f "cpu_s=%U+%S" "$bin" bench settle --threads 1 "$@"; } 2>&1 | tr '\n' ' ')
    echo "$who $out" | tee -a "$log"
  done
done
python3 - "$log" <<'PY'
import statistics as st, sys
rows = [l.split() for l in open(sys.argv[1]) if l[:1] in "AB"]
def get(r, k):
    for t in r:
        if t.startswith(k + "="):
            return sum(float(x) for x in t.split("=")[1].split("+"))
for k in ["settle_s", "win_s", "cpu_s"]:
    a = [get(r, k) for r in rows if r[0] == "A"]
    b = [get(r, k) for r in rows if r[0] == "B"]
    n = min(len(a), len(b))
    paired = st.median(b[i] / a[i] for i in range(n))
    print(f"{k}: pairs={n} median A={st.median(a):.3f} B={st.median(b):.3f} "
          f"B/A={st.median(b) / st.median(a):.4f} paired B/A={paired:.4f}")
PY
rm -f "$log"
