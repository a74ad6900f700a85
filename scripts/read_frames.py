#!/usr/bin/env python3
"""Prints a summary of a soil_dem frames file (HDF5, format "soil_dem frames 1").

Usage:
    /usr/bin/python3 scripts/read_frames.py out/demo-cli/frames.h5   (make demo-cli; the node's log
    out/demo/dig.h5 has the same layout and reads the same)

Needs h5py and numpy (Debian: python3-h5py python3-numpy, installed by scripts/setup.sh).
The file is read with scripts/soil_dem_h5.py; the layout is documented in
include/soil_dem/io/hdf5_writer.h.
"""
import os
import sys

import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import soil_dem_h5  # noqa: E402


def summarize(path):
    run = soil_dem_h5.open(path)
    a = run.attrs
    count = run.frame_count
    print(f"file:      {path}")
    print(f"format:    {a.get('format', '?')}")
    print(f"scene:     {a.get('scene_name', '')} ({a.get('scene_source', '')})")
    print(f"dt:        {float(a['dt_s']):.6g} s (critical {float(a['critical_dt_s']):.6g} s)")
    print(f"materials: {', '.join(a.get('material_names', [])) or '-'}")
    print(f"walls:     {', '.join(a.get('wall_names', [])) or '-'}")
    print(f"particles: {int(a['particle_count_initial'])} initially")
    print(f"frames:    {count}")
    if not count:
        return
    first, last = run.frame(0), run.frame(count - 1)
    print(f"time:      {first['time_s']:.6g} .. {last['time_s']:.6g} s "
          f"(steps {first['step']} .. {last['step']})")
    n_first, n_last = first["position"].shape[0], last["position"].shape[0]
    print(f"active:    {n_first} in the first frame, {n_last} in the last")
    if n_last:
        x, v = last["position"], last["velocity"]
        print(f"last frame: z range {x[:, 2].min():.6g} .. {x[:, 2].max():.6g} m, "
              f"max speed {np.linalg.norm(v, axis=1).max():.6g} m/s")
    if "contacts/id_i" in last:
        print(f"contacts:  {last['contacts/id_i'].shape[0]} in the last frame")


def main(argv):
    if len(argv) != 2:
        print(__doc__.strip(), file=sys.stderr)
        return 2
    try:
        summarize(argv[1])
    except (OSError, KeyError) as e:
        print(f"read_frames.py: {argv[1]}: {e}", file=sys.stderr)
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
