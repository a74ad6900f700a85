#!/usr/bin/env python3
"""Prints a summary of a soil_dem frames file (HDF5, format "soil_dem frames 1").

Usage:
    /usr/bin/python3 scripts/read_frames.py out/demo-cli/frames.h5   (make demo-cli; the node's log
    out/demo/dig.h5 holds the same /frames group)

Needs h5py and numpy (Debian: python3-h5py python3-numpy, installed by scripts/setup.sh).
The layout is documented in include/soil_dem/io/hdf5_writer.h.
"""
import sys

import h5py
import numpy as np


def text(v):
    return v.decode() if isinstance(v, bytes) else str(v)


def summarize(path):
    with h5py.File(path, "r") as f:
        fmt = text(f.attrs.get("format", "?"))
        frames = f["frames"]
        count = int(frames.attrs["frame_count"])
        names = sorted(frames.keys())[:count]
        print(f"file:      {path}")
        print(f"format:    {fmt}")
        print(f"scene:     {text(f.attrs.get('scene_name', ''))} ({text(f.attrs.get('scene_source', ''))})")
        print(f"dt:        {float(f.attrs['dt_s']):.6g} s (critical {float(f.attrs['critical_dt_s']):.6g} s)")
        materials = [text(m) for m in f.attrs.get("material_names", [])]
        walls = [text(w) for w in f.attrs.get("wall_names", [])]
        print(f"materials: {', '.join(materials) or '-'}")
        print(f"walls:     {', '.join(walls) or '-'}")
        print(f"particles: {int(f.attrs['particle_count_initial'])} initially")
        print(f"frames:    {count}")
        if not names:
            return
        first, last = frames[names[0]], frames[names[-1]]
        print(f"time:      {float(first.attrs['time_s']):.6g} .. {float(last.attrs['time_s']):.6g} s "
              f"(steps {int(first.attrs['step'])} .. {int(last.attrs['step'])})")
        n_first, n_last = first["position"].shape[0], last["position"].shape[0]
        print(f"active:    {n_first} in the first frame, {n_last} in the last")
        if n_last:
            x = last["position"][()]
            v = last["velocity"][()]
            print(f"last frame: z range {x[:, 2].min():.6g} .. {x[:, 2].max():.6g} m, "
                  f"max speed {np.linalg.norm(v, axis=1).max():.6g} m/s")
        if "contacts" in last:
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
