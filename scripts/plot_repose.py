#!/usr/bin/env python3
"""Plots a `soil_dem labtest repose` run (docs/lab-tests.md, "Angle of repose") as PNG.

Usage:
    /usr/bin/python3 scripts/plot_repose.py RUN [--out DIR] [--seed SEED]

RUN is the output folder of `soil_dem labtest repose SCENE.yaml --out RUN`: it holds
repose_profile.csv (seed, sector, bin, radius_m, height_m, grains, fitted), repose_sectors.csv
(seed, sector, angle_deg, slope, intercept_m, foot_radius_m, points, fitted) and
repose_properties.csv (as written by src/engine/labtest/repose_results.cpp). DIR defaults to
RUN; SEED to the first seed of the run. Writes
    repose_profile.png  the free surface (height of the highest grain top against the distance
                        from the axis) of every sector of that seed's heap, the bins in the fit
                        filled, and each sector's fitted line over its fitted range
    repose_sectors.png  the fitted angle per sector of every seed, with the mean over the seeds
Exits 1 when RUN holds no profile.

Needs matplotlib (Debian: python3-matplotlib).
"""
import argparse
import csv
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402


def read(path):
    with open(path, newline="") as f:
        return [{k: float(v) for k, v in row.items()} for row in csv.DictReader(f)]


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("run")
    ap.add_argument("--out")
    ap.add_argument("--seed", type=int)
    args = ap.parse_args()
    out = args.out or args.run
    profile_path = os.path.join(args.run, "repose_profile.csv")
    if not os.path.exists(profile_path):
        print(f"{profile_path}: no repose profile", file=sys.stderr)
        return 1
    bins = read(profile_path)
    sectors = read(os.path.join(args.run, "repose_sectors.csv"))
    props = read(os.path.join(args.run, "repose_properties.csv"))
    if not bins or not sectors or not props:
        print(f"{args.run}: no rows", file=sys.stderr)
        return 1
    seeds = sorted({int(s["seed"]) for s in sectors}, key=[int(s["seed"]) for s in sectors].index)
    seed = args.seed if args.seed is not None else seeds[0]
    if seed not in seeds:
        print(f"{args.run}: no seed {seed} (seeds: {seeds})", file=sys.stderr)
        return 1
    summary = props[0]
    mine = [s for s in sectors if int(s["seed"]) == seed]
    heap = next(p for p in props if int(p["seed"]) == seed)

    fig, ax = plt.subplots(figsize=(7.5, 4.2))
    for s in mine:
        k = int(s["sector"])
        pts = [b for b in bins if int(b["seed"]) == seed and int(b["sector"]) == k]
        colour = f"C{k % 10}"
        r = [1e3 * b["radius_m"] for b in pts]
        h = [1e3 * b["height_m"] for b in pts]
        ax.plot(r, h, "-", color=colour, lw=0.6, alpha=0.6)
        fr = [1e3 * b["radius_m"] for b in pts if b["fitted"]]
        fh = [1e3 * b["height_m"] for b in pts if b["fitted"]]
        ax.plot(fr, fh, "o", color=colour, ms=3)
        if s["fitted"] and fr:
            x = [min(fr), max(fr)]
            y = [s["intercept_m"] * 1e3 + s["slope"] * xi for xi in x]
            ax.plot(x, y, "-", color=colour, lw=1.8, label=f"sector {k}: {s['angle_deg']:.1f} deg")
    ax.set_xlabel("distance from the tube's axis [mm]")
    ax.set_ylabel("free surface above the floor [mm]")
    ax.set_title(f"seed {seed}: {heap['repose_angle_deg']:.2f} deg (std over sectors "
                 f"{heap['sector_std_deg']:.2f} deg); over {int(summary['heaps'])} heaps "
                 f"{summary['repose_angle_deg']:.2f} +- {summary['seed_std_deg']:.2f} deg", fontsize=9)
    ax.set_aspect("equal", adjustable="datalim")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=7, ncol=2)
    fig.tight_layout()
    os.makedirs(out, exist_ok=True)
    fig.savefig(os.path.join(out, "repose_profile.png"), dpi=110)
    plt.close(fig)

    fig, ax = plt.subplots(figsize=(6.0, 3.6))
    for j, sd in enumerate(seeds):
        pts = [s for s in sectors if int(s["seed"]) == sd and s["fitted"]]
        ax.plot([s["sector"] for s in pts], [s["angle_deg"] for s in pts], "o-", color=f"C{j % 10}",
                label=f"seed {sd}")
    ax.axhline(summary["repose_angle_deg"], color="k", lw=1, ls="--", label="mean over the seeds")
    ax.set_xlabel("azimuthal sector")
    ax.set_ylabel("fitted angle [deg]")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(os.path.join(out, "repose_sectors.png"), dpi=110)
    plt.close(fig)
    for f in ("repose_profile.png", "repose_sectors.png"):
        print(f"wrote {os.path.join(out, f)}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
