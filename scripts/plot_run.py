#!/usr/bin/env python3
"""Turns a soil_dem run's timeseries CSV, or the tool series of an HDF5 file, into PNG plots of its
tools.

Usage:
    /usr/bin/python3 scripts/plot_run.py RUN [--out DIR]

RUN is a run's output folder (the timeseries file is timeseries.csv, or the one CSV there with a
time_s column), the CSV file itself, or an HDF5 file with tool series: `soil_dem run`'s frames
file or soil_dem_node's log (/tools/NAME/series, read with scripts/soil_dem_h5.py). DIR defaults
to the run folder. For each tool NAME found in the columns (tool.NAME.fx_N, ... as written by
src/engine/io/timeseries_writer.cpp; from HDF5, the same quantities of the tool series) it writes
    NAME_forces.png  force of the particles on the tool vs time: world x, y, z components and the
                     horizontal magnitude (the draft force of the run summary); body-frame
                     components below when the run recorded them (tool_forces_body)
    NAME_fill.png    particles in the bucket cavity vs time: count and mass (tool_fill)
    NAME_work.png    cumulative work of the tool on the soil vs time (tool_work)
A plot is skipped, with a note, when its columns are missing. Exits 1 when no plot was written.

Needs numpy and matplotlib (Debian: python3-numpy python3-matplotlib, installed by
scripts/setup.sh).
"""
import argparse
import csv
import os
import re
import sys

import numpy as np
import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402


def find_csv(run):
    if os.path.isfile(run):
        return run
    if not os.path.isdir(run):
        sys.exit(f"plot_run.py: {run}: no such file or folder")
    default = os.path.join(run, "timeseries.csv")
    if os.path.isfile(default):
        return default
    found = []
    for name in sorted(os.listdir(run)):
        path = os.path.join(run, name)
        if name.endswith(".csv") and os.path.isfile(path):
            with open(path, newline="") as f:
                header = next(csv.reader(f), [])
            if "time_s" in header:
                found.append(path)
    if len(found) != 1:
        sys.exit(f"plot_run.py: {run}: expected timeseries.csv or one CSV with a time_s column, "
                 f"found {len(found)}")
    return found[0]


def read_csv(path):
    with open(path, newline="") as f:
        rows = list(csv.reader(f))
    if not rows:
        sys.exit(f"plot_run.py: {path}: empty file")
    header = rows[0]
    body = [r for r in rows[1:] if r]
    if not body:
        sys.exit(f"plot_run.py: {path}: no data rows")
    data = np.array([[float(v) for v in r] for r in body], dtype=float)
    return {name: data[:, i] for i, name in enumerate(header)}


def read_h5(path):
    """The tool series of an HDF5 run file as the CSV's columns (one time axis: every tool's series
    has the same rows)."""
    sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
    import soil_dem_h5
    try:
        run = soil_dem_h5.open(path)
        series = {tool: run.tool_series(tool) for tool in run.tools}
    except (OSError, KeyError) as e:
        sys.exit(f"plot_run.py: {path}: {e}")
    if not series:
        sys.exit(f"plot_run.py: {path}: no tool series (/tools/NAME/series)")
    cols = {"time_s": next(iter(series.values()))["time"]}
    for tool, s in series.items():
        key = f"tool.{tool}."
        for i, c in enumerate("xyz"):
            cols[key + f"f{c}_N"] = s["force"][:, i]
            cols[key + f"body_f{c}_N"] = s["force_body"][:, i]
        cols[key + "work_J"] = s["work"]
        cols[key + "fill_count"] = s["fill_count"].astype(float)
        cols[key + "fill_mass_kg"] = s["fill_mass"]
        cols[key + "fill_solid_volume_m3"] = s["fill_solid_volume"]
    return cols


def tool_names(columns):
    names = []
    for c in columns:
        m = re.match(r"tool\.(.+)\.[^.]+$", c)
        if m and m.group(1) not in names:
            names.append(m.group(1))
    return names


def plot_forces(cols, t, tool, out_dir, title):
    key = f"tool.{tool}."
    world = [key + c for c in ("fx_N", "fy_N", "fz_N")]
    body = [key + c for c in ("body_fx_N", "body_fy_N", "body_fz_N")]
    if not all(c in cols for c in world):
        return None
    has_body = all(c in cols for c in body)
    fig, axes = plt.subplots(2 if has_body else 1, 1, figsize=(9, 7 if has_body else 4.5), sharex=True,
                             squeeze=False)
    ax = axes[0][0]
    fx, fy, fz = (cols[c] for c in world)
    ax.plot(t, fx, label="$F_x$")
    ax.plot(t, fy, label="$F_y$")
    ax.plot(t, fz, label="$F_z$")
    ax.plot(t, np.hypot(fx, fy), "k--", lw=1.2, label="draft $|F_{xy}|$")
    ax.set_ylabel("force, world frame (N)")
    ax.set_title(f"{title}: force of the soil on tool '{tool}'")
    ax.axhline(0, color="0.6", lw=0.6)
    ax.grid(True, alpha=0.3)
    ax.legend(loc="best", fontsize=9)
    if has_body:
        ax = axes[1][0]
        for c, lbl in zip(body, ("$F_x$ body", "$F_y$ body", "$F_z$ body")):
            ax.plot(t, cols[c], label=lbl)
        ax.set_ylabel("force, bucket frame (N)")
        ax.axhline(0, color="0.6", lw=0.6)
        ax.grid(True, alpha=0.3)
        ax.legend(loc="best", fontsize=9)
    axes[-1][0].set_xlabel("time (s)")
    fig.tight_layout()
    path = os.path.join(out_dir, f"{tool}_forces.png")
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path


def plot_fill(cols, t, tool, out_dir, title):
    key = f"tool.{tool}."
    count, mass = key + "fill_count", key + "fill_mass_kg"
    if count not in cols and mass not in cols:
        return None
    fig, ax = plt.subplots(figsize=(9, 4.5))
    lines = []
    if count in cols:
        lines += ax.plot(t, cols[count], color="C0", label="count")
        ax.set_ylabel("particles in the cavity")
        ax2 = ax.twinx() if mass in cols else None
    else:
        ax2 = ax
    if mass in cols:
        lines += ax2.plot(t, cols[mass], color="C3", ls="--", label="mass")
        ax2.set_ylabel("fill mass (kg)")
    vol = key + "fill_solid_volume_m3"
    if vol in cols and len(t):
        ax.set_title(f"{title}: fill of tool '{tool}' (final: {cols[count][-1]:.0f} particles, "
                     f"{cols[mass][-1]:.4g} kg, solid {cols[vol][-1]:.4g} m$^3$)"
                     if count in cols and mass in cols else f"{title}: fill of tool '{tool}'")
    else:
        ax.set_title(f"{title}: fill of tool '{tool}'")
    ax.set_xlabel("time (s)")
    ax.grid(True, alpha=0.3)
    ax.legend(lines, [ln.get_label() for ln in lines], loc="upper left", fontsize=9)
    fig.tight_layout()
    path = os.path.join(out_dir, f"{tool}_fill.png")
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path


def plot_work(cols, t, tool, out_dir, title):
    key = f"tool.{tool}.work_J"
    if key not in cols:
        return None
    fig, ax = plt.subplots(figsize=(9, 4.5))
    ax.plot(t, cols[key], color="C2")
    ax.set_xlabel("time (s)")
    ax.set_ylabel("cumulative work on the soil (J)")
    ax.set_title(f"{title}: work of tool '{tool}' (final {cols[key][-1]:.4g} J)")
    ax.grid(True, alpha=0.3)
    fig.tight_layout()
    path = os.path.join(out_dir, f"{tool}_work.png")
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path


def main():
    ap = argparse.ArgumentParser(description="PNG plots of a soil_dem run's tool timeseries")
    ap.add_argument("run", help="run output folder or timeseries CSV")
    ap.add_argument("--out", help="folder for the PNG files (default: the run folder)")
    args = ap.parse_args()

    is_h5 = os.path.isfile(args.run) and args.run.endswith(".h5")
    path = args.run if is_h5 else find_csv(args.run)
    cols = read_h5(path) if is_h5 else read_csv(path)
    if "time_s" not in cols:
        sys.exit(f"plot_run.py: {path}: no time_s column")
    t = cols["time_s"]
    out_dir = args.out or (args.run if os.path.isdir(args.run) else os.path.dirname(path) or ".")
    os.makedirs(out_dir, exist_ok=True)
    title = os.path.basename(os.path.normpath(os.path.dirname(os.path.abspath(path))))

    tools = tool_names(cols)
    if not tools:
        sys.exit(f"plot_run.py: {path}: no tool columns (add tool_forces, tool_fill, tool_work to the "
                 "scene's outputs.timeseries.quantities)")
    written = []
    for tool in tools:
        for what, fn in (("forces", plot_forces), ("fill", plot_fill), ("work", plot_work)):
            p = fn(cols, t, tool, out_dir, title)
            if p:
                written.append(p)
                print(f"wrote {p}")
            else:
                print(f"plot_run.py: tool '{tool}': no {what} columns in {path}, skipped", file=sys.stderr)
    return 0 if written else 1


if __name__ == "__main__":
    sys.exit(main())
