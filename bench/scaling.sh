#!/usr/bin/env bash
# scaling.sh - time per particle-step and peak memory of `soil_dem bench settle` against N.
#
# For each N in SIZES runs the settle benchmark under /usr/bin/time -v and prints N, the window
# particle-steps/s, ns per particle-step, the coordination number, and the peak RSS per particle.
# Knobs: SIZES ["1000 10000 100000 1000000"], THREADS [1], S [4000] settle steps, W [1000].
set -euo pipefail
export PATH=/usr/bin:/bin:$PATH
REPO=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
SOIL_DEM=${SOIL_DEM:-$REPO/build/bin/soil_dem}
SIZES=${SIZES:-"1000 10000 100000 1000000"}
THREADS=${THREADS:-1}
S=${S:-4000}
W=${W:-1000}
printf '%-9s %-7s %-11s %-9s %-6s %-10s %s\n' N threads pss_win ns/p-step Z rss_MB B/particle
for n in $SIZES; do
  log=$(mktemp)
  /usr/bin/time -v "$SOIL_DEM" bench settle --particles "$n" --steps "$S" --window "$W" \
    --threads "$THREADS" >"$log.out" 2>"$log"
  line=$(cat "$log.out")
  pss=$(sed -n 's/.*pss_win=\([^ ]*\).*/\1/p' <<<"$line")
  np=$(sed -n 's/.*N=\([^ ]*\).*/\1/p' <<<"$line")
  z=$(sed -n 's/.* Z=\([^ ]*\).*/\1/p' <<<"$line")
  rss_kb=$(sed -n 's/.*Maximum resident set size (kbytes): \([0-9]*\).*/\1/p' "$log")
  awk -v n="$np" -v t="$THREADS" -v p="$pss" -v z="$z" -v r="$rss_kb" 'BEGIN {
    printf "%-9d %-7d %-11.4g %-9.1f %-6.3f %-10.1f %.0f\n", n, t, p, 1e9 / p, z, r / 1024, r * 1024 / n }'
  rm -f "$log" "$log.out"
done
