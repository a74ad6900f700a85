#!/usr/bin/env python3
"""Plots the curves of a `soil_dem labtest` run (docs/lab-tests.md) as PNG.

Usage:
    /usr/bin/python3 scripts/plot_labtest.py RUN [--out DIR]

RUN is the output folder of `soil_dem labtest KIND SCENE.yaml --out RUN`: it holds one
KIND_<sigma3>kPa.csv per confining pressure (columns as written by
src/engine/labtest/results.cpp: axial_strain, volumetric_strain, s1_Pa, ..., q_Pa, p_Pa,
inertial_number, porosity, time_s) and KIND_properties.csv. DIR defaults to RUN. Writes
    KIND_curves.png   deviatoric stress q and volumetric strain e_v against axial strain e_1
                      (compression positive: e_v < 0 is dilation), one line per pressure, the
                      peak marked
    KIND_pq.png       the stress paths in the p-q plane with the critical-state line q = M p
                      through the residual states (the M that the run printed)
Exits 1 when RUN holds no curve.

Needs numpy and matplotlib (Debian: python3-numpy python3-matplotlib, installed by
scripts/setup.sh).
"""
import argparse
import csv
import glob
import os
import re
import sys

import numpy as np
import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402


def read_csv(path):
    with open(path, newline="") as f:
        rows = list(csv.DictReader(f))
    if not rows:
        return {}
    return {k: np.array([float(r[k]) for r in rows]) for k in rows[0]}


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("run")
    ap.add_argument("--out")
    a = ap.parse_args()
    out = a.out or a.run
    curves = []
    for path in glob.glob(os.path.join(a.run, "*_*kPa.csv")):
        m = re.match(r"(triaxial|biaxial)_([0-9.e+-]+)kPa\.csv$", os.path.basename(path))
        if m:
            curves.append((float(m.group(2)), m.group(1), read_csv(path)))
    if not curves:
        print(f"plot_labtest.py: {a.run}: no triaxial_*kPa.csv or biaxial_*kPa.csv", file=sys.stderr)
        return 1
    curves.sort(key=lambda c: c[0])
    kind = curves[0][1]
    os.makedirs(out, exist_ok=True)

    fig, (ax_q, ax_v) = plt.subplots(2, 1, sharex=True, figsize=(7, 7))
    for kpa, _, c in curves:
        e1 = 100 * c["axial_strain"]
        q = 1e-3 * c["q_Pa"]
        line, = ax_q.plot(e1, q, label=f"$\\sigma_3$ = {kpa:g} kPa")
        k = int(np.argmax(q))
        ax_q.plot(e1[k], q[k], "o", color=line.get_color())
        ax_v.plot(e1, 100 * c["volumetric_strain"], color=line.get_color())
    ax_q.set_ylabel("deviatoric stress q = $\\sigma_1 - \\sigma_3$ (kPa)")
    ax_q.legend()
    ax_q.grid(alpha=0.3)
    ax_v.set_xlabel("axial strain $\\varepsilon_1$ (%)")
    ax_v.set_ylabel("volumetric strain $\\varepsilon_v$ (%, + compression)")
    ax_v.grid(alpha=0.3)
    ax_q.set_title(f"{kind} test: {os.path.basename(os.path.normpath(a.run))}")
    fig.tight_layout()
    p1 = os.path.join(out, f"{kind}_curves.png")
    fig.savefig(p1, dpi=120)
    plt.close(fig)

    fig, ax = plt.subplots(figsize=(6, 5))
    pmax = 0
    for kpa, _, c in curves:
        ax.plot(1e-3 * c["p_Pa"], 1e-3 * c["q_Pa"], label=f"$\\sigma_3$ = {kpa:g} kPa")
        pmax = max(pmax, 1e-3 * c["p_Pa"].max())
    props = os.path.join(a.run, f"{kind}_properties.csv")
    if os.path.isfile(props):
        pr = read_csv(props)
        m = np.sum(pr["p_residual_Pa"] * pr["q_residual_Pa"]) / np.sum(pr["p_residual_Pa"] ** 2)
        ps = np.array([0, pmax])
        ax.plot(ps, m * ps, "k--", label=f"critical state q = {m:.3f} p")
        ax.plot(1e-3 * pr["p_residual_Pa"], 1e-3 * pr["q_residual_Pa"], "ks")
    ax.set_xlabel("mean stress p (kPa)")
    ax.set_ylabel("deviatoric stress q (kPa)")
    ax.grid(alpha=0.3)
    ax.legend()
    fig.tight_layout()
    p2 = os.path.join(out, f"{kind}_pq.png")
    fig.savefig(p2, dpi=120)
    plt.close(fig)
    print(p1)
    print(p2)
    return 0


if __name__ == "__main__":
    sys.exit(main())
