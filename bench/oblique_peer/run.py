#!/usr/bin/python3
"""Oblique impact of a sphere on a rigid plane (Hertz-Mindlin, mu = 0.3, free rotation,
no gravity) in LAMMPS, as test/engine/oblique_impact_test.cpp sets it up in soil_dem.

Runs LAMMPS (`lmp` or `lmp_serial` on PATH, or $LMP) once per case with in.oblique.template
and prints J_t/(mu J_n), the restitution, I w/(R |J_t|) and the normalised recoil of the
contact point for each tangential variant.  Usage:

    /usr/bin/python3 bench/oblique_peer/run.py [--variants mindlin_rescale,mindlin,...]
                                                [--restitution 1.0,0.7] [--fractions 0.1,0.3]
                                                [--kt-null] [--check-forms] [--keep DIR]
"""
import argparse
import math
import os
import shutil
import subprocess
import sys
import tempfile

HERE = os.path.dirname(os.path.abspath(__file__))
TEMPLATE = os.path.join(HERE, "in.oblique.template")

# The soil_dem case (test/engine/oblique_impact_test.cpp, test_scenes.h).
RHO, E, NU = 2699.0, 7.0e10, 0.30           # al_alloy
E_WALL = 1e30                                # rigid wall, nu 0.3
MU, SPEED, R = 0.3, 1.0, 0.01
FRACTIONS = [0.1, 0.2, 0.3, 0.45, 0.6, 0.8, 1.0, 1.2]   # tan(theta) / (3.5 mu (1 + e))
RESTITUTIONS = [1.0, 0.7]
VARIANTS = ["mindlin_rescale", "mindlin", "mindlin/force", "mindlin_rescale/force"]

G = E / (2 * (1 + NU))
G_WALL = E_WALL / (2 * (1 + NU))
# soil_dem's pair moduli (src/engine/contact/pair_params.cpp): Hertz E* and Mindlin G*.
E_STAR = 1.0 / ((1 - NU**2) / E + (1 - NU**2) / E_WALL)
G_STAR = 1.0 / ((2 - NU) / G + (2 - NU) / G_WALL)
RAYLEIGH = math.pi * R * math.sqrt(RHO / G) / (0.1631 * NU + 0.8766)
DT = 0.01 * RAYLEIGH

# LAMMPS 29Sep2021 fix wall/gran granular hertz/material takes one modulus E_in and Poisson
# ratio for the wall-particle pair and uses F = 4/3 E_eff sqrt(R delta) delta with
# E_eff = E_in / (2 (1 - nu)) (measured here: the maximum overlap and contact duration of a
# head-on impact, see README.md).  E_in is chosen so that E_eff = soil_dem's E*.
E_IN = 2 * (1 - NU) * E_STAR
# Mindlin k_t = 8 G* a, given explicitly (k_t is multiplied by a in LAMMPS' mindlin models;
# NULL, LAMMPS' own mixing for a wall, gives 0.4696 of this here: see --kt-null).
KT = 8 * G_STAR
# Tangential damping (e < 1): soil_dem c_t = c_n sqrt(k_t / S_n) = c_n sqrt(4 G*/E*).
X_GAMMAT = math.sqrt(4 * G_STAR / E_STAR)


def find_lmp():
    for name in [os.environ.get("LMP"), "lmp", "lmp_serial"]:
        if name and shutil.which(name):
            return shutil.which(name)
    sys.exit("run.py: no LAMMPS executable (lmp or lmp_serial) on PATH; set $LMP")


def read_dump(path):
    lines = open(path).read().split("\n")
    i = next(k for k, l in enumerate(lines) if l.startswith("ITEM: ATOMS"))
    keys = lines[i].split()[2:]
    return dict(zip(keys, map(float, lines[i + 1].split())))


def lammps(lmp, inp):
    out = subprocess.run([lmp, "-in", inp, "-log", "none", "-screen", "none"],
                         capture_output=True, text=True)
    if out.returncode != 0:
        raise RuntimeError(f"{inp}: lmp failed\n{out.stdout}\n{out.stderr}")


def head_on_restitution(lmp, workdir, alpha):
    """Restitution of a head-on impact at 1 m/s with `damping tsuji` and coefficient alpha."""
    prefix = os.path.join(workdir, "calibrate")
    text = open(TEMPLATE).read().format(
        D=2 * R, rho=RHO, z0=R + 20.5 * SPEED * DT, vx=0.0, vz=-SPEED, dt=DT, nsteps=3000,
        prefix=prefix, normal=f"hertz/material {E_IN:.17g} {alpha:.17g} {NU}",
        damping="tsuji limit_damping",
        tangential=f"mindlin {KT:.17g} 0.0 {MU}")
    open(prefix + ".in", "w").write(text)
    lammps(lmp, prefix + ".in")
    return read_dump(prefix + ".after")["vz"] / -read_dump(prefix + ".before")["vz"]


# In LAMMPS 29Sep2021 fix wall/gran the hertz/material damping argument with `damping tsuji`
# acts as the damping coefficient alpha itself (eta_n = alpha sqrt(m_eff k_n)), not as the
# restitution it should be converted from (measured: 0.7 gives e = 0.32).  The form,
# eta_n ~ sqrt(m k_n) ~ delta^(1/4), is soil_dem's (c_n = 2 zeta sqrt(m* S_n)), so alpha is
# found by bisection to give the wanted head-on restitution (with limit_damping, as used in
# the sweep); the two normal laws are then the same.
_ALPHA = {}


def tsuji_alpha(lmp, workdir, e):
    if e not in _ALPHA:
        lo, hi = 0.0, 3.0          # restitution falls as alpha grows
        for _ in range(50):
            mid = 0.5 * (lo + hi)
            if head_on_restitution(lmp, workdir, mid) > e:
                lo = mid
            else:
                hi = mid
            if hi - lo < 1e-7:
                break
        _ALPHA[e] = 0.5 * (lo + hi)
    return _ALPHA[e]


def run_case(lmp, workdir, variant, e, frac, kt=None):
    theta = math.atan(frac * 3.5 * MU * (1 + e))
    vx, vz = SPEED * math.sin(theta), -SPEED * math.cos(theta)
    gap = 20.5 * -vz * DT
    if e >= 1.0:
        damping = "viscoelastic"          # with eta_n0 = 0 below: no damping at all
        normal = f"hertz/material {E_IN:.17g} 0.0 {NU}"
    else:
        # eta_n0 is the coefficient alpha (see tsuji_alpha).  limit_damping: no attractive normal
        # force at the end of the contact (soil_dem clips f_n at 0 for Hertz pairs); without it
        # LAMMPS keeps friction mu |f_n| during the tensile tail and J_t/(mu J_n) > 1 in sliding.
        damping = "tsuji limit_damping"
        normal = f"hertz/material {E_IN:.17g} {tsuji_alpha(lmp, workdir, e):.17g} {NU}"
    kt_arg = "NULL" if kt == "NULL" else f"{KT:.17g}"
    tangential = f"{variant} {kt_arg} {X_GAMMAT:.17g} {MU}"
    tag = f"{variant.replace('/', '_')}_e{e:g}_f{frac:g}" + ("_null" if kt == "NULL" else "")
    prefix = os.path.join(workdir, tag)
    text = open(TEMPLATE).read().format(
        D=2 * R, rho=RHO, z0=R + gap, vx=vx, vz=vz, dt=DT, nsteps=6000, prefix=prefix,
        normal=normal, damping=damping, tangential=tangential)
    inp = prefix + ".in"
    open(inp, "w").write(text)
    lammps(lmp, inp)
    b, a = read_dump(prefix + ".before"), read_dump(prefix + ".after")
    m = b["mass"]
    inertia = 0.4 * m * R * R
    if not (a["z"] > R and a["vz"] > 0):
        raise RuntimeError(f"{tag}: sphere has not left the wall after the run")
    jn = m * (a["vz"] - b["vz"])
    jt = m * (a["vx"] - b["vx"])
    slip_in = b["vx"] - R * b["omegay"]
    slip_out = a["vx"] - R * a["omegay"]
    return {
        "ratio": abs(jt) / (MU * jn),
        "e": a["vz"] / -b["vz"],
        "spin": inertia * a["omegay"] / (R * abs(jt)) if jt != 0 else float("nan"),
        "slip_in": slip_in, "slip_out": slip_out,
        # normalised incidence / recoil of the contact point (Thornton's Psi without the
        # (1-nu)/(2-nu) factor): Psi = 2 v_contact,t / (mu (1 + e) v_n,in)
        "psi1": 2 * slip_in / (MU * (1 + e) * -b["vz"]),
        "psi2": 2 * slip_out / (MU * (1 + e) * -b["vz"]),
    }


RULES = {
    # f_{n-1} -> f_n in a sticking step, k = k_t(a_n), q = a_n / a_{n-1}, u = slip velocity
    "incremental, no rescale: f = f_old - k u dt": lambda f, q: f,
    "incremental, rescale on unloading: f = min(q, 1) f_old - k u dt": lambda f, q: min(q, 1.0) * f,
    "total form: f = -k(a) xi, xi += u dt": lambda f, q: q * f,
    "total form, xi scaled by a/a_old on unloading": lambda f, q: q * min(q, 1.0) * f,
}


def check_forms(lmp, workdir, variants):
    """Which update rule each LAMMPS variant follows, from a per-step dump of the e = 1,
    0.1-of-the-limit impact (sticking steps only): the residual of each candidate rule as a
    fraction of one step's increment k u dt (median, max)."""
    m_over = {}
    for variant in variants:
        theta = math.atan(0.1 * 3.5 * MU * 2)
        vx, vz = SPEED * math.sin(theta), -SPEED * math.cos(theta)
        prefix = os.path.join(workdir, "forms_" + variant.replace("/", "_"))
        text = open(TEMPLATE).read().format(
            D=2 * R, rho=RHO, z0=R + 20.5 * -vz * DT, vx=vx, vz=vz, dt=DT, nsteps=1000,
            prefix=prefix, normal=f"hertz/material {E_IN:.17g} 0.0 {NU}", damping="viscoelastic",
            tangential=f"{variant} {KT:.17g} 0.0 {MU}")
        text = text.replace("run             1000",
                            f"dump            d all custom 1 {prefix}.traj z vx omegay fx fz mass\n"
                            "dump_modify     d format float %.17g\nrun             1000")
        open(prefix + ".in", "w").write(text)
        lammps(lmp, prefix + ".in")
        lines = open(prefix + ".traj").read().split("\n")
        rows = [list(map(float, lines[i + 1].split())) for i, l in enumerate(lines)
                if l.startswith("ITEM: ATOMS")]
        res = {k: [] for k in RULES}
        for n in range(1, len(rows)):
            z, vxn, wy, fx, fz, m = rows[n]
            z0, fx0 = rows[n - 1][0], rows[n - 1][3]
            ov, ov0 = R - z, R - z0
            if ov <= 0 or ov0 <= 0 or abs(fx) > 0.999 * MU * fz:
                continue
            inertia = 0.4 * m * R * R
            # the force of step n saw the half-step velocities (velocity Verlet)
            u = (vxn - 0.5 * DT * fx / m) - R * (wy + 0.5 * DT * (R - 0.5 * ov) * fx / inertia)
            q = math.sqrt(ov / ov0)
            inc = -KT * math.sqrt(R * ov) * u * DT
            for k, rule in RULES.items():
                res[k].append(abs(fx - (rule(fx0, q) + inc)) / abs(inc))
        print(f"# {variant}: sticking steps {len(res[next(iter(RULES))])}")
        for k, r in res.items():
            r.sort()
            print(f"#   {k:66s} median {r[len(r) // 2]:.2e}  max {r[-1]:.2e}")


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--variants", default=",".join(VARIANTS))
    ap.add_argument("--restitution", default=",".join(map(str, RESTITUTIONS)))
    ap.add_argument("--fractions", default=",".join(map(str, FRACTIONS)))
    ap.add_argument("--kt-null", action="store_true",
                    help="also run mindlin_rescale with k_t = NULL (LAMMPS' own mixing)")
    ap.add_argument("--check-forms", action="store_true",
                    help="only identify each variant's update rule from a per-step dump")
    ap.add_argument("--keep", help="keep the LAMMPS inputs and dumps in this folder")
    args = ap.parse_args()
    lmp = find_lmp()
    variants = args.variants.split(",")
    es = [float(x) for x in args.restitution.split(",")]
    fracs = [float(x) for x in args.fractions.split(",")]
    ver = subprocess.run([lmp, "-h"], capture_output=True, text=True).stdout
    ver = next((l.strip() for l in ver.splitlines() if "Large-scale" in l), "?")
    print(f"# {lmp}: {ver}")
    print(f"# dt = 0.01 Rayleigh = {DT:.6g} s; E* = {E_STAR:.6g} Pa (E_in = {E_IN:.6g}), "
          f"k_t = 8 G* a, 8 G* = {KT:.6g} Pa, x_gammat = {X_GAMMAT:.5f}")
    workdir = args.keep or tempfile.mkdtemp(prefix="oblique_peer_")
    os.makedirs(workdir, exist_ok=True)
    if args.check_forms:
        check_forms(lmp, workdir, variants)
        if not args.keep:
            shutil.rmtree(workdir, ignore_errors=True)
        return
    runs = [(v, None) for v in variants]
    if args.kt_null:
        runs.append(("mindlin_rescale", "NULL"))
    for e in es:
        if e < 1.0:
            print(f"# e = {e:g}: damping tsuji, alpha = {tsuji_alpha(lmp, workdir, e):.6f} "
                  f"(head-on restitution {head_on_restitution(lmp, workdir, tsuji_alpha(lmp, workdir, e)):.5f})")
    print("| variant | e | tan(theta)/(3.5 mu (1+e)) | J_t/(mu J_n) | e measured | I w/(R J_t) "
          "| slip in -> out (m/s) | Psi1 | Psi2 |")
    print("|---|---|---|---|---|---|---|---|---|")
    for variant, kt in runs:
        for e in es:
            for f in fracs:
                r = run_case(lmp, workdir, variant, e, f, kt)
                name = variant + (" (k_t NULL)" if kt else "")
                print(f"| {name} | {e:g} | {f:g} | {r['ratio']:.4f} | {r['e']:.4f} | {r['spin']:.4f} "
                      f"| {r['slip_in']:.4f} -> {r['slip_out']:.4f} | {r['psi1']:.3f} | {r['psi2']:.3f} |",
                      flush=True)
    if not args.keep:
        shutil.rmtree(workdir, ignore_errors=True)


if __name__ == "__main__":
    main()
