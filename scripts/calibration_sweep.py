#!/usr/bin/python3
"""calibration_sweep - seed 001's calibration findings on the biaxial test (docs/calibration.md).

One-at-a-time sweeps around config/scenes/biaxial_sand.yaml: the micro friction mu
(interactions.0.friction), the rolling friction mu_r (interactions.0.rolling_friction) and the
grains' Young's modulus E (materials.0.youngs_modulus), each a `soil_dem labtest biaxial` run in
its own folder, all through scripts/sweep_runner.py (--jobs N local processes or --scheduler ADDR).
Writes sweep.csv (one row per run: the parameters and the fitted properties) and
    sweep_friction.png   peak and residual friction angle against mu and against mu_r
    sweep_modulus.png    q against e1 for each E (the initial slope) and E50 against E
into --out, and prints the table.

  scripts/calibration_sweep.py [--out DIR] [--jobs N | --scheduler ADDR] [--set KEY=VALUE ...]
                               [--quick] [--plot-only]
"""
import argparse
import csv
import os
import sys

REPO = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
sys.path.insert(0, os.path.join(REPO, "scripts"))
import sweep_runner  # noqa: E402

SCENE = os.path.join(REPO, "config", "scenes", "biaxial_sand.yaml")
BASE = {"mu": 0.5, "mu_r": 0.1, "E": 5.0e7}  # the scene's own values
KEYS = {"mu": "interactions.0.friction", "mu_r": "interactions.0.rolling_friction", "E": "materials.0.youngs_modulus"}
SWEEPS = {
    "mu": [0.1, 0.2, 0.3, 0.5, 0.8],
    "mu_r": [0.0, 0.05, 0.1, 0.2, 0.4],
    "E": [1.25e7, 5.0e7, 2.0e8],
}
# One confining pressure and 12 % axial strain keep the sweep at a few minutes on two cores.
FIXED = ["labtest.confining_pressures=[100e3]", "labtest.max_axial_strain=0.12"]
QUICK = ["particles.0.random.count=200", "walls.0.box.max=[0.018,0.018,0.018]",
         "particles.0.random.region.box.max=[0.0168,0.0168,0.0168]"]


def points():
    seen = []
    for name, values in SWEEPS.items():
        for v in values:
            p = dict(BASE)
            p[name] = v
            if p not in seen:
                seen.append(p)
    return seen


def tag(p):
    return "mu%g_mur%g_E%g" % (p["mu"], p["mu_r"], p["E"])


def read_csv(path):
    with open(path) as f:
        return list(csv.DictReader(f))


def plot(rows, out):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    def sweep(name):
        sel = [r for r in rows if all(r[k] == BASE[k] for k in BASE if k != name)]
        return sorted(sel, key=lambda r: r[name])

    fig, ax = plt.subplots(1, 2, figsize=(10, 4))
    for a, name, label in ((ax[0], "mu", r"micro friction $\mu$ ($\mu_r$ = %g)" % BASE["mu_r"]),
                           (ax[1], "mu_r", r"rolling friction $\mu_r$ ($\mu$ = %g)" % BASE["mu"])):
        s = sweep(name)
        a.plot([r[name] for r in s], [r["phi_peak_deg"] for r in s], "o-", label="peak")
        a.plot([r[name] for r in s], [r["phi_residual_deg"] for r in s], "s--", label="residual")
        a.set_xlabel(label)
        a.set_ylabel("macro friction angle (deg)")
        a.grid(alpha=0.3)
        a.legend()
    fig.suptitle("biaxial test, 100 kPa: macro friction against micro friction and rolling resistance")
    fig.tight_layout()
    fig.savefig(os.path.join(out, "sweep_friction.png"), dpi=110)
    plt.close(fig)

    fig, ax = plt.subplots(1, 2, figsize=(10, 4))
    s = sweep("E")
    for r in s:
        c = read_csv(os.path.join(out, "runs", r["tag"], "biaxial_100kPa.csv"))
        ax[0].plot([float(x["axial_strain"]) for x in c], [float(x["q_Pa"]) * 1e-3 for x in c],
                   label="E = %g MPa" % (r["E"] * 1e-6))
    ax[0].set_xlabel("axial strain $e_1$")
    ax[0].set_ylabel("q (kPa)")
    ax[0].grid(alpha=0.3)
    ax[0].legend()
    ax[1].loglog([r["E"] * 1e-6 for r in s], [r["e50_Pa"] * 1e-6 for r in s], "o-", label="E50")
    ax[1].set_xlabel("grain Young's modulus E (MPa)")
    ax[1].set_ylabel("E50 (MPa)")
    ax[1].grid(alpha=0.3, which="both")
    ax2 = ax[1].twinx()
    ax2.semilogx([r["E"] * 1e-6 for r in s], [r["phi_peak_deg"] for r in s], "s--", color="C1", label="peak phi")
    ax2.set_ylabel("peak friction angle (deg)", color="C1")
    # The same span as the friction plots' (about 25 deg), so that "hardly" reads as such.
    mid = sum(r["phi_peak_deg"] for r in s) / len(s)
    ax2.set_ylim(mid - 12.5, mid + 12.5)
    ax2.legend(loc="lower right")
    ax[1].legend(loc="upper left")
    fig.suptitle("biaxial test, 100 kPa: the modulus sets the initial slope, hardly the strength")
    fig.tight_layout()
    fig.savefig(os.path.join(out, "sweep_modulus.png"), dpi=110)
    plt.close(fig)


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--out", default=os.path.join(REPO, "out", "calibration_sweep"))
    ap.add_argument("--jobs", type=int, default=1)
    ap.add_argument("--scheduler", default=None)
    ap.add_argument("--threads", type=int, default=1, help="threads per run")
    ap.add_argument("--set", action="append", default=[], help="extra scene override for every run")
    ap.add_argument("--quick", action="store_true", help="the 200-grain sample of the CI test")
    ap.add_argument("--plot-only", action="store_true", help="re-plot an existing sweep.csv")
    ap.add_argument("--soil-dem", default=os.environ.get("SOIL_DEM", os.path.join(REPO, "build", "bin", "soil_dem")))
    a = ap.parse_args()
    out = os.path.abspath(a.out)
    if a.plot_only:
        rows = [{k: (v if k == "tag" else float(v)) for k, v in r.items()} for r in read_csv(os.path.join(out, "sweep.csv"))]
        plot(rows, out)
        return
    sets = FIXED + (QUICK if a.quick else []) + a.set
    pts = points()
    jobs = []
    for p in pts:
        d = os.path.join(out, "runs", tag(p))
        argv = [os.path.abspath(a.soil_dem), "labtest", "biaxial", SCENE, "--out", d, "--threads", str(a.threads)]
        for s in sets + ["%s=%.9g" % (KEYS[k], p[k]) for k in KEYS]:
            argv += ["--set", s]
        jobs.append({"argv": argv, "log": os.path.join(d, "labtest.log")})
    print("calibration_sweep: %d runs of %s (%s), %s" % (len(jobs), os.path.relpath(SCENE, REPO), ", ".join(sets),
                                                        "Dask at " + a.scheduler if a.scheduler else "%d local process(es)" % a.jobs))
    sys.stdout.flush()
    done = sweep_runner.runner_for(a.scheduler, a.jobs).run(jobs)
    rows = []
    for p, j, (rc, wall) in zip(pts, jobs, done):
        if rc != 0:
            print("%s: labtest failed (exit %d), see %s" % (tag(p), rc, j["log"]))
            continue
        props = read_csv(os.path.join(os.path.dirname(j["log"]), "biaxial_properties.csv"))[0]
        row = dict(p, tag=tag(p), wall_s=wall)
        for k in ("phi_peak_deg", "phi_residual_deg", "e50_Pa", "q_peak_Pa", "e1_peak", "psi_deg", "consolidated_porosity"):
            row[k] = float(props[k])
        rows.append(row)
    cols = ["tag", "mu", "mu_r", "E", "phi_peak_deg", "phi_residual_deg", "e50_Pa", "q_peak_Pa", "e1_peak", "psi_deg",
            "consolidated_porosity", "wall_s"]
    os.makedirs(out, exist_ok=True)
    with open(os.path.join(out, "sweep.csv"), "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=cols)
        w.writeheader()
        w.writerows(rows)
    print("| mu | mu_r | E (MPa) | phi peak (deg) | phi residual (deg) | E50 (MPa) | e1 at peak | psi (deg) | wall (s) |")
    print("|---|---|---|---|---|---|---|---|---|")
    for r in rows:
        print("| %g | %g | %g | %.2f | %.2f | %.2f | %.4f | %.1f | %.0f |"
              % (r["mu"], r["mu_r"], r["E"] * 1e-6, r["phi_peak_deg"], r["phi_residual_deg"], r["e50_Pa"] * 1e-6,
                 r["e1_peak"], r["psi_deg"], r["wall_s"]))
    if len(rows) == len(pts):
        plot(rows, out)
        print("wrote %s/sweep.csv, sweep_friction.png, sweep_modulus.png" % out)
    else:
        sys.exit("calibration_sweep: %d of %d runs failed: no plots" % (len(pts) - len(rows), len(pts)))


if __name__ == "__main__":
    main()
