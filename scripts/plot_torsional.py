#!/usr/bin/env python3
"""Plots a `soil_dem labtest torsional_shear` run (docs/lab-tests.md) as PNG.

Usage:
    /usr/bin/python3 scripts/plot_torsional.py RUN [--out DIR]

RUN is the output folder of `soil_dem labtest torsional_shear SCENE.yaml --out RUN`: it holds
torsional_shear.csv (amplitude, cycle, time_s, rotation_rad, torque_Nm, shear_strain,
shear_stress_Pa, vertical_stress_Pa, height_m) and torsional_shear_properties.csv (one line per
amplitude, as written by src/engine/labtest/torsional_results.cpp). DIR defaults to RUN. Writes
    torsional_loops.png  shear stress against shear strain, one panel per amplitude: every cycle
                         (the first, from rest, thin), with G and D of the analysed cycles
    torsional_G_D.png    secant shear modulus G and damping ratio D against the strain amplitude
Exits 1 when RUN holds no rows.

Needs numpy and matplotlib (Debian: python3-numpy python3-matplotlib).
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
    args = ap.parse_args()
    out = args.out or args.run
    rows_path = os.path.join(args.run, "torsional_shear.csv")
    if not os.path.exists(rows_path):
        print(f"{rows_path}: no torsional shear rows", file=sys.stderr)
        return 1
    rows = read(rows_path)
    props = read(os.path.join(args.run, "torsional_shear_properties.csv"))
    if not rows or not props:
        print(f"{args.run}: no rows", file=sys.stderr)
        return 1
    n = len(props)
    fig, axes = plt.subplots(1, n, figsize=(4.2 * n, 3.8), squeeze=False)
    for a, (ax, p) in enumerate(zip(axes[0], props)):
        mine = [r for r in rows if int(r["amplitude"]) == a]
        cycles = sorted({int(r["cycle"]) for r in mine})
        for c in cycles:
            pts = [r for r in mine if int(r["cycle"]) == c]
            g = [100 * r["shear_strain"] for r in pts] + [100 * pts[0]["shear_strain"]]
            t = [1e-3 * r["shear_stress_Pa"] for r in pts] + [1e-3 * pts[0]["shear_stress_Pa"]]
            ax.plot(g, t, lw=0.6 if c == 0 else 1.4, alpha=0.5 if c == 0 else 1.0, label=f"cycle {c + 1}")
        ax.set_title(f"gamma_a = {100 * p['target_shear_strain']:.3g} %\n"
                     f"G = {1e-6 * p['shear_modulus_Pa']:.4g} MPa, D = {p['damping_ratio']:.3f}", fontsize=9)
        ax.set_xlabel("shear strain gamma [%]")
        ax.set_ylabel("shear stress tau [kPa]")
        ax.grid(alpha=0.3)
        ax.legend(fontsize=7)
    fig.tight_layout()
    os.makedirs(out, exist_ok=True)
    fig.savefig(os.path.join(out, "torsional_loops.png"), dpi=110)
    plt.close(fig)

    fig, (ax1, ax2) = plt.subplots(1, 2, figsize=(8.4, 3.6))
    ga = [100 * p["shear_strain_amplitude"] for p in props]
    ax1.semilogx(ga, [1e-6 * p["shear_modulus_Pa"] for p in props], "o-")
    ax1.set_xlabel("shear strain amplitude [%]")
    ax1.set_ylabel("secant shear modulus G [MPa]")
    ax1.grid(alpha=0.3, which="both")
    ax2.semilogx(ga, [p["damping_ratio"] for p in props], "s-", color="C3")
    ax2.set_xlabel("shear strain amplitude [%]")
    ax2.set_ylabel("damping ratio D [-]")
    ax2.grid(alpha=0.3, which="both")
    fig.tight_layout()
    fig.savefig(os.path.join(out, "torsional_G_D.png"), dpi=110)
    plt.close(fig)
    for f in ("torsional_loops.png", "torsional_G_D.png"):
        print(f"wrote {os.path.join(out, f)}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
