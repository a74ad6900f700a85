#!/usr/bin/env bash
# reference_dig.sh - the full-size reference dig of config/scenes/reference_dig.yaml (seed 002's
# Soil 1, plain bucket, 111,730 grains), the accuracy reference of the speed/accuracy study.
# It runs for hours on a 2-core machine, so it runs in two stages that each survive a stop:
#   1. the deposition, once: the settled bed is saved to OUT/bed.h5 (about 15 minutes at one thread);
#   2. the dig from that bed, with a checkpoint every 0.25 s of simulated time; run the script
#      again after a stop and it resumes from the last checkpoint (soil_dem run --resume), with the
#      same outputs, bit for bit, as a run that never stopped (same THREADS).
#
#   bench/reference_dig.sh [OUT=out/reference_dig_full] [THREADS=1]
#
# SOIL_DEM overrides the tool (default build/bin/soil_dem). Outputs: OUT/run/ (timeseries.csv,
# frames.h5 with the bucket's series, dig_summary.yaml), OUT/bed.log, OUT/run.log (appended).
set -euo pipefail
here=$(cd "$(dirname "$0")/.." && pwd)
out=${1:-$here/out/reference_dig_full}
threads=${2:-1}
tool=${SOIL_DEM:-$here/build/bin/soil_dem}
mkdir -p "$out"
out=$(cd "$out" && pwd)

if [ ! -f "$out/bed.h5" ]; then
  echo "reference_dig: depositing the bed (log: $out/bed.log)"
  "$tool" run "$here/config/scenes/reference_dig.yaml" --threads "$threads" --out "$out/deposition" \
    --set simulation.duration=0.0001 --save-bed "$out/bed.h5.part" > "$out/bed.log" 2>&1
  mv "$out/bed.h5.part" "$out/bed.h5"
fi

# The dig's scene: the reference scene from the saved bed, without the deposition it already had,
# with checkpoints. Written once: a resume needs the scene file that wrote the checkpoint.
scene=$out/reference_dig_from_bed.yaml
if [ ! -f "$scene" ]; then
  /usr/bin/python3 - "$here/config/scenes/reference_dig.yaml" "$scene" "$here" <<'PY'
import os, re, sys
src, dst, root = sys.argv[1:4]
text = open(src).read()
text = re.sub(r"^particles:\n(  .*\n)+", "particles: {from_file: bed.h5}\n", text, count=1, flags=re.M)
text = re.sub(r"^deposition: .*\n", "", text, flags=re.M)
urdf = os.path.relpath(os.path.join(root, "urdf"), os.path.dirname(dst))
text = text.replace("../../urdf/", urdf + "/")
text = text.replace("  frames: {file: frames.h5, interval: 0.5, compression: 4}",
                    "  frames: {file: frames.h5, interval: 0.5, compression: 4}\n"
                    "  checkpoint: {file: checkpoint.h5, interval: 0.25}")
assert "from_file" in text and "checkpoint:" in text, "reference_dig.yaml changed: update this script"
open(dst, "w").write("# Written by bench/reference_dig.sh: do not edit while a run is resumable.\n" + text)
PY
fi

resume=()
[ -f "$out/run/checkpoint.h5" ] && resume=(--resume)
echo "reference_dig: dig ${resume[*]:-from the start} (log: $out/run.log)"
"$tool" run "$scene" --threads "$threads" --out "$out/run" "${resume[@]}" >> "$out/run.log" 2>&1
tail -n 30 "$out/run.log"
