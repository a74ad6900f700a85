#!/usr/bin/env python3
"""Plots a `soil_dem labtest footing` run (docs/lab-tests.md, "Shallow strip footing") as PNG.

Usage:
    /usr/bin/python3 scripts/plot_footing.py RUN [--out DIR]

RUN is the output folder of `soil_dem labtest footing SCENE.yaml --out RUN`: it holds
footing.csv (settlement_over_B, q_over_gamma_B, ... as written by
src/engine/labtest/footing_results.cpp), footing_properties.csv and footing.h5. DIR defaults
to RUN. Writes
    footing_curve.png      q / (gamma B) against s / B, q_u marked, with 0.5 N_gamma of the
                           formula at the compared friction angle when the run had one
    footing_mechanism.png  the failure mechanism: the mean grain displacement from the start of
                           the loading to q_u (group /mechanism of footing.h5, metres), arrows
                           over its magnitude, the footing drawn at its start
Exits 1 when RUN holds no footing run.

Needs numpy, matplotlib and h5py (Debian: python3-numpy python3-matplotlib python3-h5py).
"""
import argparse
import csv
import os
import sys

import numpy as np
import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402


def read_csv(path):
    with open(path, newline="") as f:
        rows = list(csv.DictReader(f))
    return {k: np.array([float(r[k]) for r in rows]) for k in rows[0]} if rows else {}


def read_properties(path):
    with open(path, newline="") as f:
        return {r["property"]: float(r["value"]) for r in csv.DictReader(f)}


def plot_curve(curve, props, out):
    fig, ax = plt.subplots(figsize=(6, 4.5))
    ax.plot(curve["settlement_over_B"], curve["q_over_gamma_B"], "-", color="C0", label="DEM")
    gb = props["unit_weight"] * props["width"]
    ax.plot([props["settlement_over_B_at_q_u"]], [props["q_u"] / gb], "o", color="C3",
            label="q_u (%s)" % ("peak" if props["q_u_is_peak"] else "at the settlement criterion"))
    if "n_gamma_formula" in props:
        ax.axhline(0.5 * props["n_gamma_formula"], color="C2", ls="--",
                   label="0.5 N_gamma at phi = %.1f deg" % props["friction_angle"])
    ax.set_xlabel("s / B")
    ax.set_ylabel("q / (gamma B)")
    ax.set_title("strip footing, B = %.3g m, N_gamma measured %.3g" % (props["width"], props["n_gamma_measured"]))
    ax.grid(alpha=0.3)
    ax.legend()
    fig.tight_layout()
    fig.savefig(out, dpi=130)
    plt.close(fig)


def plot_mechanism(h5path, props, out):
    import h5py

    with h5py.File(h5path, "r") as f:
        g = f["mechanism"]
        x, z = g["x_m"][()], g["z_m"][()]
        ux, uz, n = g["displacement_x_m"][()], g["displacement_z_m"][()], g["grains"][()]
        s = g.attrs["settlement_m"]
        xc, zb = g.attrs["footing_centre_x_m"], g.attrs["footing_base_z_m"]
    mag = np.hypot(ux, uz)
    mag = np.where(n > 0, mag, np.nan)
    fig, ax = plt.subplots(figsize=(8, 4.5))
    im = ax.pcolormesh(x, z, mag * 1e3, shading="nearest", cmap="viridis")
    fig.colorbar(im, ax=ax, label="|u| (mm)")
    X, Z = np.meshgrid(x, z)
    keep = n > 0
    ax.quiver(X[keep], Z[keep], ux[keep], uz[keep], color="w", scale_units="xy", angles="xy",
              scale=max(np.nanmax(mag), 1e-12) / (0.8 * (x[1] - x[0] if len(x) > 1 else 1)))
    b = props["width"]
    ax.add_patch(plt.Rectangle((xc - b / 2, zb), b, 0.15 * b, color="0.4"))
    ax.set_aspect("equal")
    ax.set_xlabel("x (m)")
    ax.set_ylabel("z (m)")
    ax.set_title("grain displacement from the start of the loading to q_u (s = %.3g mm)" % (s * 1e3))
    fig.tight_layout()
    fig.savefig(out, dpi=130)
    plt.close(fig)


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("run")
    ap.add_argument("--out")
    a = ap.parse_args()
    out = a.out or a.run
    csv_path = os.path.join(a.run, "footing.csv")
    if not os.path.exists(csv_path):
        print("plot_footing: %s holds no footing.csv" % a.run, file=sys.stderr)
        return 1
    os.makedirs(out, exist_ok=True)
    curve = read_csv(csv_path)
    props = read_properties(os.path.join(a.run, "footing_properties.csv"))
    plot_curve(curve, props, os.path.join(out, "footing_curve.png"))
    print("wrote", os.path.join(out, "footing_curve.png"))
    plot_mechanism(os.path.join(a.run, "footing.h5"), props, os.path.join(out, "footing_mechanism.png"))
    print("wrote", os.path.join(out, "footing_mechanism.png"))
    return 0


if __name__ == "__main__":
    sys.exit(main())
