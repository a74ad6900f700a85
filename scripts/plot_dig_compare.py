#!/usr/bin/env python3
"""plot_dig_compare - the draft force, vertical force and fill of several runs of one dig, overlaid.

    /usr/bin/python3 scripts/plot_dig_compare.py RUN_DIR... --names a,b,... --out FIG.png
        [--tool bucket] [--smooth 0.1]

Each RUN_DIR is a `soil_dem run` output folder with timeseries.csv (tool_forces and tool_fill).
The forces are the horizontal magnitude (draft) and the vertical component of the soil's force
on the tool, as running means over --smooth seconds (the raw rows scatter by the grain-scale
force chains); the fill is the mass in the bucket cavity. Needs numpy and matplotlib.
"""
import argparse
import csv
import os

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402


def read(folder, tool):
    cols = {"t": "time_s", "fx": "tool.%s.fx_N" % tool, "fy": "tool.%s.fy_N" % tool,
            "fz": "tool.%s.fz_N" % tool, "fill": "tool.%s.fill_mass_kg" % tool}
    out = {k: [] for k in cols}
    with open(os.path.join(folder, "timeseries.csv")) as f:
        for row in csv.DictReader(f):
            for k, c in cols.items():
                out[k].append(float(row[c]))
    return {k: np.array(v) for k, v in out.items()}


def running_mean(t, y, width):
    if width <= 0 or len(t) < 2:
        return y
    n = max(1, int(round(width / np.median(np.diff(t)))))
    kernel = np.ones(n) / n
    return np.convolve(y, kernel, mode="same")


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("runs", nargs="+")
    ap.add_argument("--names", default="")
    ap.add_argument("--out", required=True)
    ap.add_argument("--tool", default="bucket")
    ap.add_argument("--smooth", type=float, default=0.1, help="s, running-mean width of the forces")
    a = ap.parse_args()
    names = a.names.split(",") if a.names else [os.path.basename(os.path.normpath(r)) for r in a.runs]
    if len(names) != len(a.runs):
        ap.error("--names needs one name per run")
    fig, axes = plt.subplots(3, 1, figsize=(8, 9), sharex=True)
    for run, name in zip(a.runs, names):
        s = read(run, a.tool)
        draft = np.hypot(s["fx"], s["fy"])
        axes[0].plot(s["t"], running_mean(s["t"], draft, a.smooth) / 1e3, label=name, lw=1)
        axes[1].plot(s["t"], running_mean(s["t"], s["fz"], a.smooth) / 1e3, label=name, lw=1)
        axes[2].plot(s["t"], s["fill"], label=name, lw=1)
    axes[0].set_ylabel("draft force (kN, %.2g s mean)" % a.smooth)
    axes[1].set_ylabel("vertical force (kN, %.2g s mean)" % a.smooth)
    axes[2].set_ylabel("fill (kg)")
    axes[2].set_xlabel("time (s)")
    for ax in axes:
        ax.grid(alpha=0.3)
        ax.legend(loc="upper left", fontsize=8)
    fig.tight_layout()
    fig.savefig(a.out, dpi=110)
    print("wrote", a.out)


if __name__ == "__main__":
    main()
