#!/usr/bin/env python3
"""Plots the curves of a `soil_dem labtest direct_shear` run (docs/lab-tests.md) as PNG.

Usage:
    /usr/bin/python3 scripts/plot_direct_shear.py RUN [--out DIR]

RUN is the output folder of `soil_dem labtest direct_shear SCENE.yaml --out RUN`: one
direct_shear_<k>.csv per normal stress (columns as written by
src/engine/labtest/direct_shear_results.cpp: displacement_m, shear_force_N, ...,
shear_stress_Pa, normal_stress_Pa, stress_ratio, dilation_m, ...), direct_shear_properties.csv
and direct_shear_envelope.csv. DIR defaults to RUN. Writes
    direct_shear_curves.png    shear stress tau (corrected area), tau / sigma_n and the cap's
                               rise (dilation positive) against the horizontal displacement, one line per
                               normal stress, the peak (largest tau / sigma_n) marked
    direct_shear_envelope.png  peak and residual (sigma_n, tau) points with the fitted
                               Mohr-Coulomb lines
Exits 1 when RUN holds no curve.

Needs numpy and matplotlib (Debian: python3-numpy python3-matplotlib, installed by
scripts/setup.sh).
"""
import argparse
import csv
import glob
import math
import os
import re
import sys

import numpy as np
import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402


def read_rows(path):
    with open(path, newline="") as f:
        return list(csv.DictReader(f))


def columns(rows):
    return {k: np.array([float(r[k]) for r in rows]) for k in rows[0]} if rows else {}


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("run")
    ap.add_argument("--out")
    a = ap.parse_args()
    out = a.out or a.run
    paths = sorted(glob.glob(os.path.join(a.run, "direct_shear_*.csv")),
                   key=lambda p: int(re.search(r"_(\d+)\.csv$", p).group(1)) if re.search(r"_(\d+)\.csv$", p) else 0)
    paths = [p for p in paths if re.search(r"direct_shear_\d+\.csv$", p)]
    if not paths:
        print(f"plot_direct_shear.py: {a.run}: no direct_shear_<k>.csv", file=sys.stderr)
        return 1
    props = read_rows(os.path.join(a.run, "direct_shear_properties.csv"))
    env_path = os.path.join(a.run, "direct_shear_envelope.csv")
    env = {r["envelope"]: r for r in read_rows(env_path)} if os.path.isfile(env_path) else {}
    os.makedirs(out, exist_ok=True)

    fig, (ax1, ax3, ax2) = plt.subplots(3, 1, sharex=True, figsize=(7, 9))
    for k, path in enumerate(paths):
        c = columns(read_rows(path))
        if not c:
            continue
        u = c["displacement_m"] * 1e3
        label = f"sigma_n = {float(props[k]['normal_stress_Pa']) * 1e-3:g} kPa" if k < len(props) else path
        line, = ax1.plot(u, c["shear_stress_Pa"] * 1e-3, label=label)
        # The peak as the engine defines it (direct_shear_results.h): the row of the largest
        # tau / sigma_n, row 0 (the consolidated state) excluded.
        i = 1 + int(np.argmax(c["stress_ratio"][1:])) if len(u) > 1 else 0
        ax1.plot([u[i]], [c["shear_stress_Pa"][i] * 1e-3], "o", color=line.get_color())
        ax3.plot([u[i]], [c["stress_ratio"][i]], "o", color=line.get_color())
        ax3.plot(u, c["stress_ratio"], color=line.get_color())
        ax2.plot(u, c["dilation_m"] * 1e3, color=line.get_color())
    ax1.set_ylabel("shear stress tau (kPa, corrected area)")
    ax1.legend()
    ax1.grid(alpha=0.3)
    ax3.set_ylabel("tau / sigma_n")
    ax3.grid(alpha=0.3)
    ax2.set_xlabel("horizontal displacement u (mm)")
    ax2.set_ylabel("cap rise (mm, dilation > 0)")
    ax2.grid(alpha=0.3)
    fig.suptitle("direct shear")
    fig.tight_layout()
    p1 = os.path.join(out, "direct_shear_curves.png")
    fig.savefig(p1, dpi=120)
    plt.close(fig)
    print(f"wrote {p1}")

    fig, ax = plt.subplots(figsize=(6, 5))
    s_max = 0
    for key, mark in (("peak", "o"), ("residual", "s")):
        s = np.array([float(p[f"sigma_{key}_Pa"]) for p in props]) * 1e-3
        t = np.array([float(p[f"tau_{key}_Pa"]) for p in props]) * 1e-3
        s_max = max(s_max, s.max())
        pts, = ax.plot(s, t, mark, label=key)
        if key in env:
            phi = float(env[key]["phi_rad"])
            c0 = float(env[key]["cohesion_Pa"]) * 1e-3
            xs = np.array([0, 1.1 * s.max()])
            ax.plot(xs, c0 + xs * math.tan(phi), "-", color=pts.get_color(),
                    label=f"{key}: phi = {math.degrees(phi):.1f} deg, c = {c0:.3g} kPa")
    ax.set_xlim(0, 1.1 * s_max)
    ax.set_ylim(bottom=0)
    ax.set_xlabel("normal stress sigma_n (kPa)")
    ax.set_ylabel("shear stress tau (kPa)")
    ax.legend()
    ax.grid(alpha=0.3)
    fig.tight_layout()
    p2 = os.path.join(out, "direct_shear_envelope.png")
    fig.savefig(p2, dpi=120)
    plt.close(fig)
    print(f"wrote {p2}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
