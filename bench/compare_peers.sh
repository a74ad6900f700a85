#!/usr/bin/env bash
# compare_peers.sh - our engine beside LIGGGHTS on the shared "settle" peer scene, in one run.
#
# For every N in SIZES and every width T in THREADS (and REPEATS times over), runs
#   ours:     build/bin/soil_dem bench settle --particles N --steps S --window W --threads T
#             (OpenMP, T threads), which prints a line with key=value fields, pss_win among them
#   LIGGGHTS: liggghts -in $PEERS_DIR/in.settle.liggghts on the lattice of $PEERS_DIR/gen_scene.py,
#             T MPI ranks, exactly as $PEERS_DIR/run_peers.sh runs it ("full" mode: settle S
#             steps, then a W-step window on the settled bed, timed by LIGGGHTS' "Loop time")
# one right after the other, so that both see the same machine (the shared README measured
# +-20 % drift over minutes), and prints their window particle-steps/s and the ratio.
# Peak RSS comes from /usr/bin/time -v (summed over MPI ranks for LIGGGHTS).
#
# Environment knobs (defaults in brackets):
#   SIZES [10000]    N; a multiple of 25 (25 lattice layers, as in the peer scene)
#   THREADS [1 2]    OpenMP threads (ours) = MPI ranks (LIGGGHTS)
#   REPEATS [1]      rounds; with more than one, the median ratio per (N, T) is printed too
#   S [4000]         settle steps      W [1000 for N <= 20000, else 500] window steps
#   PEERS_DIR [<repo>/../shared/peers]   the shared peer scene and driver
#   SOIL_DEM [<repo>/build/bin/soil_dem] our command-line tool
#   WORK [/tmp/soil_dem_compare]         logs and data files
#   TIMEOUT [900]    seconds per run
#   ENGINES [ours liggghts]              leave one out to run only the other
set -euo pipefail
export PATH=/usr/bin:/bin:$PATH

REPO=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
PEERS_DIR=${PEERS_DIR:-$(dirname "$REPO")/shared/peers}
SOIL_DEM=${SOIL_DEM:-$REPO/build/bin/soil_dem}
SIZES=${SIZES:-10000}
THREADS=${THREADS:-"1 2"}
REPEATS=${REPEATS:-1}
S=${S:-4000}
WORK=${WORK:-/tmp/soil_dem_compare}
TIMEOUT=${TIMEOUT:-900}
ENGINES=${ENGINES:-"ours liggghts"}
DT=8.8e-5    # the peer scene's time step (README: 0.199 Rayleigh times)
NZ=25

want() { [[ " $ENGINES " == *" $1 "* ]]; }
window_for() { if [ -n "${W:-}" ]; then echo "$W"; elif [ "$1" -le 20000 ]; then echo 1000; else echo 500; fi; }

# N -> "NX NY": the peer driver's lattices, else the most nearly square NX x NY = N / 25
lattice_for() {
    case $1 in
        10000) echo "20 20"; return ;;
        20000) echo "40 20"; return ;;
        50000) echo "50 40"; return ;;
    esac
    if (($1 % NZ)); then echo "N=$1 is not a multiple of $NZ" >&2; return 1; fi
    local per=$(($1 / NZ)) nx
    for ((nx = 1; nx * nx < per; nx++)); do :; done
    while ((per % nx)); do nx=$((nx + 1)); done
    echo "$nx $((per / nx))"
}

as_root() {
    if [ "$(id -u)" = 0 ]; then "$@"
    elif command -v sudo > /dev/null; then sudo "$@"
    else echo "compare_peers.sh: need root or sudo to run: $*" >&2; return 1; fi
}

# ---- prerequisites --------------------------------------------------------------------------
for f in in.settle.liggghts gen_scene.py; do
    [ -f "$PEERS_DIR/$f" ] || { echo "compare_peers.sh: $PEERS_DIR/$f not found (set PEERS_DIR)" >&2; exit 1; }
done
if want ours && [ ! -x "$SOIL_DEM" ]; then
    echo "compare_peers.sh: $SOIL_DEM not found; run 'make build' first" >&2; exit 1
fi
need=()
want liggghts && ! command -v liggghts > /dev/null && need+=(liggghts)
want liggghts && ! command -v mpirun > /dev/null && need+=(openmpi-bin)
[ -x /usr/bin/time ] || need+=(time)
if ((${#need[@]})); then
    echo "compare_peers.sh: installing ${need[*]}"
    as_root env DEBIAN_FRONTEND=noninteractive apt-get -o DPkg::Lock::Timeout=1200 install -y "${need[@]}" ||
        { as_root env DEBIAN_FRONTEND=noninteractive apt-get update &&
          as_root env DEBIAN_FRONTEND=noninteractive apt-get -o DPkg::Lock::Timeout=1200 install -y "${need[@]}"; }
fi

mkdir -p "$WORK"
if [ "$(id -u)" = 0 ]; then
    export OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1
fi

# peak RSS in kB summed over the /usr/bin/time -v reports LOG.time.*
rss_kb() { { cat "$1".time.* 2> /dev/null || true; } | awk -F': ' '/Maximum resident set size/ {s += $2} END {printf "%.0f", s}'; }

# run_ours N T LOG -> prints pss_win (or nothing)
run_ours() {
    local n=$1 t=$2 log=$3
    rm -f "$log" "$log".time.*
    OMP_NUM_THREADS=$t timeout "$TIMEOUT" /usr/bin/time -v -o "$log.time.0" \
        "$SOIL_DEM" bench settle --particles "$n" --steps "$S" --window "$(window_for "$n")" --threads "$t" \
        > "$log" 2>&1 || echo "# ours N=$n threads=$t exited with status $? (see $log)" >&2
    parse_ours "$log"
}
# the last pss_win=<number> field in a log of ours
parse_ours() {
    { grep -oE '(^|[[:space:]])pss_win=[-+0-9.eE]+' "$1" 2> /dev/null || true; } | tail -n 1 | sed 's/.*pss_win=//'
}

# run_liggghts N T DATA LX LY LOG -> prints pss_win (or nothing); same command as run_peers.sh
run_liggghts() {
    local n=$1 t=$2 data=$3 lx=$4 ly=$5 log=$6
    local -a cmd=(liggghts -in "$PEERS_DIR/in.settle.liggghts" -log none
                  -var data "$data" -var Lx "$lx" -var Ly "$ly" -var S "$S" -var W "$(window_for "$n")" -var dt "$DT")
    rm -f "$log" "$log".time.*
    if [ "$t" = 1 ]; then
        OMP_NUM_THREADS=1 timeout "$TIMEOUT" /usr/bin/time -v -o "$log.time.0" "${cmd[@]}" > "$log" 2>&1 ||
            echo "# liggghts N=$n ranks=$t exited with status $? (see $log)" >&2
    else
        # one /usr/bin/time per rank, so that peak RSS can be summed over ranks
        OMP_NUM_THREADS=1 timeout "$TIMEOUT" mpirun -np "$t" sh -c \
            'exec /usr/bin/time -v -o "$0.time.${OMPI_COMM_WORLD_RANK:-0}" "$@"' "$log" "${cmd[@]}" \
            > "$log" 2>&1 || echo "# liggghts N=$n ranks=$t exited with status $? (see $log)" >&2
    fi
    parse_liggghts "$log" "$n"
}
# window pss from the second "Loop time of T on P procs for STEPS steps with N atoms"
parse_liggghts() {
    awk -v n="$2" '/^Loop time of/ { k++; if (k == 2 && $4 > 0) printf "%.6g\n", n * $9 / $4 }' "$1" 2> /dev/null
}

per_particle() {   # RSS_KB N -> bytes per particle
    awk -v kb="$1" -v n="$2" 'BEGIN { if (kb > 0) printf "%.0f", kb * 1024 / n; else printf "-" }'
}
ratio() { awk -v a="$1" -v b="$2" 'BEGIN { if (a > 0 && b > 0) printf "%.3f", a / b; else printf "-" }'; }
fmt() { awk -v v="$1" 'BEGIN { if (v > 0) printf "%.3g", v; else printf "FAILED" }'; }

echo "# compare_peers.sh $(date -u +%FT%TZ) on $(hostname): $(getconf _NPROCESSORS_ONLN) cores, $(lscpu | sed -n 's/^Model name: *//p')"
dpkg-query -W -f '# ${Package} ${Version}\n' liggghts openmpi-bin 2> /dev/null || true
echo "# scene: settle (R=5 mm, Hertz-Mindlin, floor + 4 walls), dt=$DT s, S=$S settle steps, window W(N)=$(for n in $SIZES; do printf '%s:%s ' "$n" "$(window_for "$n")"; done)"
echo "# pss = window particle-steps/s; ratio = ours/liggghts; RSS/particle = peak RSS / N (includes fixed overhead)"
echo "# threads: OpenMP threads (ours) = MPI ranks (liggghts); logs in $WORK"
printf '%-8s %-7s %-6s %-12s %-12s %-8s %-16s %-16s\n' N threads round ours_pss liggghts_pss ratio ours_B/particle liggghts_B/particle

failed=0
ROWS=$WORK/rows.tsv
: > "$ROWS"
for ((rep = 1; rep <= REPEATS; rep++)); do
    for n in $SIZES; do
        read -r nx ny < <(lattice_for "$n")
        data=$WORK/lattice_$n.data
        read -r _ lx ly _ < <(/usr/bin/python3 "$PEERS_DIR/gen_scene.py" lattice "$nx" "$ny" "$NZ" "$data")
        for t in $THREADS; do
            ours="" lig="" ours_rss=0 lig_rss=0
            if want ours; then
                ours=$(run_ours "$n" "$t" "$WORK/ours_${n}_t${t}_r${rep}.log")
                ours_rss=$(rss_kb "$WORK/ours_${n}_t${t}_r${rep}.log")
                [ -n "$ours" ] || failed=1
            fi
            if want liggghts; then
                lig=$(run_liggghts "$n" "$t" "$data" "$lx" "$ly" "$WORK/liggghts_${n}_p${t}_r${rep}.log")
                lig_rss=$(rss_kb "$WORK/liggghts_${n}_p${t}_r${rep}.log")
                [ -n "$lig" ] || failed=1
            fi
            r=$(ratio "${ours:-0}" "${lig:-0}")
            printf '%-8s %-7s %-6s %-12s %-12s %-8s %-16s %-16s\n' "$n" "$t" "$rep" \
                "$(want ours && fmt "${ours:-0}" || echo -)" "$(want liggghts && fmt "${lig:-0}" || echo -)" "$r" \
                "$(per_particle "${ours_rss:-0}" "$n")" "$(per_particle "${lig_rss:-0}" "$n")"
            printf '%s\t%s\t%s\n' "$n" "$t" "$r" >> "$ROWS"
        done
    done
done

if ((REPEATS > 1)); then
    echo "# median ratio (ours/liggghts) over $REPEATS rounds"
    printf '%-8s %-7s %-12s %s\n' N threads median_ratio rounds_with_both
    awk -F'\t' '$3 != "-" { k = $1 SUBSEP $2; v[k] = v[k] " " $3; c[k]++; if (!(k in seen)) { seen[k] = 1; order[++m] = k } }
        END { for (i = 1; i <= m; i++) { k = order[i]; split(k, nt, SUBSEP); cnt = split(substr(v[k], 2), a, " ")
                  for (x = 1; x <= cnt; x++) for (y = x + 1; y <= cnt; y++) if (a[y] + 0 < a[x] + 0) { tmp = a[x]; a[x] = a[y]; a[y] = tmp }
                  med = (cnt % 2) ? a[(cnt + 1) / 2] : (a[cnt / 2] + a[cnt / 2 + 1]) / 2
                  printf "%-8s %-7s %-12.3f %d\n", nt[1], nt[2], med, cnt } }' "$ROWS"
fi
exit "$failed"
