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
For an oedometer run (RUN holds oedometer.csv: phase, displacement_m, top_force_N, ...,
axial_stress_Pa, lateral_stress_Pa, ...) it writes instead
    oedometer_loop.png    the plate force against the plate displacement, loading and
                          unloading (the seed 003 load curve)
    oedometer_stress.png  axial stress against axial strain with the secant and unloading
                          moduli of oedometer_properties.csv, and lateral against axial stress
                          with K0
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


def plot_oedometer(run, out):
    c = read_csv(os.path.join(run, "oedometer.csv"))
    if not c:
        print(f"plot_labtest.py: {run}/oedometer.csv: no rows", file=sys.stderr)
        return 1
    props = {}
    path = os.path.join(run, "oedometer_properties.csv")
    if os.path.isfile(path):
        with open(path, newline="") as f:
            props = {r["property"]: float(r["value"]) for r in csv.DictReader(f)}
    os.makedirs(out, exist_ok=True)
    load = c["phase"] <= 1
    unload = c["phase"] == 2
    # The unloading branch starts at the peak: draw it from the last loading row on.
    k = int(np.nonzero(load)[0][-1])
    unload[k] = True
    name = os.path.basename(os.path.normpath(run))

    fig, ax = plt.subplots(figsize=(6, 5))
    d = 1e3 * c["displacement_m"]
    f = 1e-3 * c["top_force_N"]
    ax.plot(d[load], f[load], label="loading")
    ax.plot(d[unload], f[unload], label="unloading")
    ax.set_xlabel("plate displacement (mm, into the sample)")
    ax.set_ylabel("plate force (kN)")
    ax.set_title(f"oedometer: {name}")
    ax.grid(alpha=0.3)
    ax.legend()
    fig.tight_layout()
    p1 = os.path.join(out, "oedometer_loop.png")
    fig.savefig(p1, dpi=120)
    plt.close(fig)

    fig, (ax_s, ax_k) = plt.subplots(1, 2, figsize=(11, 4.5))
    e = 100 * c["axial_strain"]
    sa = 1e-3 * c["axial_stress_Pa"]
    sl = 1e-3 * c["lateral_stress_Pa"]
    ax_s.plot(e[load], sa[load], label="loading")
    ax_s.plot(e[unload], sa[unload], label="unloading")
    if "secant_modulus" in props:
        m = props["secant_modulus"]
        ax_s.plot([e[0], e[k]], [sa[0], sa[0] + 1e-3 * m * (e[k] - e[0]) / 100], "k--",
                  label=f"secant M = {1e-6 * m:.4g} MPa")
    if "unloading_modulus" in props:
        mu = props["unloading_modulus"]
        ee = np.array([e[k] - 100 * 0.5 * props["peak_stress"] / mu, e[k]])
        ax_s.plot(ee, sa[k] + 1e-3 * mu * (ee - e[k]) / 100, "k:", label=f"unloading M = {1e-6 * mu:.4g} MPa")
    ax_s.set_xlabel("axial strain (%)")
    ax_s.set_ylabel("axial stress (kPa)")
    ax_s.grid(alpha=0.3)
    ax_s.legend()
    ax_k.plot(sa[load], sl[load], label="loading")
    ax_k.plot(sa[unload], sl[unload], label="unloading")
    if "k0" in props:
        ax_k.plot([0, sa.max()], [0, props["k0"] * sa.max()], "k--", label=f"K0 = {props['k0']:.3f}")
    ax_k.set_xlabel("axial stress (kPa)")
    ax_k.set_ylabel("lateral stress on the cylinder (kPa)")
    ax_k.grid(alpha=0.3)
    ax_k.legend()
    fig.tight_layout()
    p2 = os.path.join(out, "oedometer_stress.png")
    fig.savefig(p2, dpi=120)
    plt.close(fig)
    print(p1)
    print(p2)
    return 0


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("run")
    ap.add_argument("--out")
    a = ap.parse_args()
    out = a.out or a.run
    if os.path.isfile(os.path.join(a.run, "oedometer.csv")):
        return plot_oedometer(a.run, out)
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
