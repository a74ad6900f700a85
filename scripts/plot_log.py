#!/usr/bin/env python3
"""PNG plots of a ROS dig: wrench, fill and energy vs simulated time, from soil_dem_node's HDF5 log
(or `soil_dem run`'s frames file of a one-tool scene: the same tool series, read with
scripts/soil_dem_h5.py) or from a rosbag recorded by `roslaunch soil_dem dig.launch record:=true`.

Usage:
    /usr/bin/python3 scripts/plot_log.py LOG.h5|FRAMES.h5|DIG.bag [--out DIR]

Writes into DIR (default: beside the input) dig_wrench.png (force of the soil on the bucket, bucket
frame, and torque about the bucket link origin), dig_fill.png (particles and mass in the bucket)
and dig_energy.png (work of the bucket on the soil, energy per excavated solid volume).
Needs numpy and matplotlib; h5py for logs, Debian's python3-rosbag for bags.
"""
import argparse
import os
import sys

import numpy as np
import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402


def from_log(path):
    sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
    import soil_dem_h5
    # The bucket's tool series: the node's log and `soil_dem run`'s frames file hold the same one.
    b = soil_dem_h5.open(path).tool_series()
    t = b["time"]
    return {
        "wrench_t": t, "force": b["mean_force_body"], "torque": b["mean_torque_body"],
        "fill_t": t, "count": b["fill_count"], "mass": b["fill_mass"],
        "energy_t": t, "work": b["work"], "epv": b["energy_per_solid_volume"],
    }


def from_bag(path):
    import rosbag
    d = {k: [] for k in ("wrench_t", "force", "torque", "fill_t", "count", "mass", "energy_t", "work", "epv")}
    with rosbag.Bag(path) as bag:
        for topic, m, _ in bag.read_messages(topics=["/soil_dem/bucket_wrench", "/soil_dem/bucket_fill",
                                                     "/soil_dem/dig_energy"]):
            t = m.header.stamp.to_sec()
            if topic.endswith("bucket_wrench"):
                d["wrench_t"].append(t)
                d["force"].append([m.wrench.force.x, m.wrench.force.y, m.wrench.force.z])
                d["torque"].append([m.wrench.torque.x, m.wrench.torque.y, m.wrench.torque.z])
            elif topic.endswith("bucket_fill"):
                d["fill_t"].append(t)
                d["count"].append(m.particle_count)
                d["mass"].append(m.mass)
            else:
                d["energy_t"].append(t)
                d["work"].append(m.work)
                d["epv"].append(m.energy_per_solid_volume)
    return {k: np.array(v) for k, v in d.items()}


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("input")
    ap.add_argument("--out")
    a = ap.parse_args()
    try:
        d = from_bag(a.input) if a.input.endswith(".bag") else from_log(a.input)
    except (OSError, KeyError) as e:
        print("plot_log: cannot read %s: %s" % (a.input, e), file=sys.stderr)
        return 1
    out = a.out or os.path.dirname(os.path.abspath(a.input))
    os.makedirs(out, exist_ok=True)
    if len(d["wrench_t"]) == 0:
        print("plot_log: no wrench samples in %s" % a.input, file=sys.stderr)
        return 1

    fig, ax = plt.subplots(2, 1, sharex=True, figsize=(8, 6))
    for i, c in enumerate("xyz"):
        ax[0].plot(d["wrench_t"], d["force"][:, i], label="F" + c)
        ax[1].plot(d["wrench_t"], d["torque"][:, i], label="T" + c)
    ax[0].set_ylabel("force on bucket (N, bucket frame)")
    ax[1].set_ylabel("torque (N m, about bucket origin)")
    ax[1].set_xlabel("simulated time (s)")
    for x in ax:
        x.legend(loc="best")
        x.grid(True)
    fig.tight_layout()
    fig.savefig(os.path.join(out, "dig_wrench.png"), dpi=120)

    fig, ax = plt.subplots(2, 1, sharex=True, figsize=(8, 5))
    ax[0].plot(d["fill_t"], d["count"])
    ax[0].set_ylabel("particles in bucket")
    ax[1].plot(d["fill_t"], d["mass"])
    ax[1].set_ylabel("mass in bucket (kg)")
    ax[1].set_xlabel("simulated time (s)")
    for x in ax:
        x.grid(True)
    fig.tight_layout()
    fig.savefig(os.path.join(out, "dig_fill.png"), dpi=120)

    fig, ax = plt.subplots(2, 1, sharex=True, figsize=(8, 5))
    ax[0].plot(d["energy_t"], d["work"])
    ax[0].set_ylabel("work on soil (J)")
    ax[1].plot(d["energy_t"], np.asarray(d["epv"]) * 1e-3)
    ax[1].set_ylabel("energy / solid volume (kJ/m^3)")
    ax[1].set_xlabel("simulated time (s)")
    for x in ax:
        x.grid(True)
    fig.tight_layout()
    fig.savefig(os.path.join(out, "dig_energy.png"), dpi=120)
    for n in ("dig_wrench.png", "dig_fill.png", "dig_energy.png"):
        print("wrote %s" % os.path.join(out, n))
    return 0


if __name__ == "__main__":
    sys.exit(main())
