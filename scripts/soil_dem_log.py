#!/usr/bin/env python3
"""Prints the dig summary of soil_dem_node's HDF5 log that `make demo` shows. The log is read with
scripts/soil_dem_h5.py, which reads `soil_dem run`'s frames files too (the same layout; the
node's log adds /series/joint_states, /series/resets and /log: include/soil_dem/session/dig_log.h).

As a module:
    import soil_dem_log
    log = soil_dem_log.read("out/demo/dig.h5")        # a soil_dem_h5.RunFile
    log.tool_series("bucket")["mean_force"]          # N x 3 numpy array, N (interval means)
    log.joint_series()["position"]                   # N x J, rad; log.joint_names
    log.joint_series()["effort"]                     # N x J, N m: the soil load's joint torques (J^T w)
    log.frame(10)["position"]                        # particles of frame 10 (dict of arrays, and "time_s")
    log.log_attrs["param:wrench_rate"]               # node parameters and run summary (strings)

As a command:
    /usr/bin/python3 scripts/soil_dem_log.py LOG.h5 [--bag BAG]

Needs h5py and numpy (Debian: python3-h5py python3-numpy, installed by scripts/setup.sh).
"""
import argparse
import math
import os
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import soil_dem_h5  # noqa: E402


def read(path):
    log = soil_dem_h5.open(path)
    if log.kind != "node log":
        raise KeyError("no /log group: a frames file of soil_dem run, not a node log")
    return log


def summary(log):
    """The dig figures the node computed (include/soil_dem/metrics/dig_metrics.h) and wrote as
    "dig:<name>" attributes of /log at shutdown: read back, not recomputed, so the CLI, the node
    and this script give one figure one definition. Plus the run's timing and the frame count."""
    attrs = log.log_attrs
    figures = {k[len("dig:"):]: float(v) for k, v in attrs.items() if k.startswith("dig:")}
    if not figures:
        raise KeyError("no dig figures in /log (the node writes them when it shuts down)")
    out = dict(figures)
    out["fill_count"] = int(out.get("fill_count", 0))
    out.update({
        "real_time_factor": float(attrs.get("run_real_time_factor", "nan")),
        "wall_time_s": float(attrs.get("run_wall_time_s", "nan")),
        "running_wall_time_s": float(attrs.get("run_running_wall_time_s", attrs.get("run_wall_time_s", "nan"))),
        "run_simulated_s": float(attrs.get("run_simulated_time_s", out.get("simulated_s", "nan"))),
        "threads": attrs.get("run_threads", "?"),
        "frames": log.frame_count,
    })
    return out


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("log")
    ap.add_argument("--bag", help="bag recorded beside the log (named in the summary)")
    a = ap.parse_args()
    try:
        s = summary(read(a.log))
    except (OSError, KeyError) as e:
        print("soil_dem_log: cannot read %s: %s" % (a.log, e), file=sys.stderr)
        return 1
    print("dig summary (%s):" % a.log)
    print("  simulated        %.3f s in %.1f s of wall-clock time (%.1f s running): real-time factor %.3g"
          " (%s threads)" % (s["run_simulated_s"], s["wall_time_s"], s["running_wall_time_s"], s["real_time_factor"],
                             s["threads"]))
    print("  draft force      peak per step %.4g N at t = %.3f s; peak of %.3g s means %.4g N at t = %.3f s;"
          " mean %.4g N over %.3g s in the soil (horizontal force of the soil on the bucket)"
          % (s["draft_peak_step_N"], s["draft_peak_step_time_s"], s["draft_interval_s"], s["draft_peak_interval_N"],
             s["draft_peak_interval_time_s"], s["draft_mean_in_soil_N"], s["time_in_soil_s"]))
    print("  vertical force   peak per step %.4g N" % s["vertical_peak_step_N"])
    bulk = s["fill_bulk_volume_m3"]
    print("  final fill       %d particles, %.4g kg, solid volume %.4g m^3%s"
          % (s["fill_count"], s["fill_mass_kg"], s["fill_solid_volume_m3"],
             "" if math.isnan(bulk) else ", bulk volume %.4g m^3 (%.3g of heaped capacity)" % (bulk, s["fill_ratio_heaped"])))
    epv = s["energy_per_solid_volume_J_m3"]
    print("  energy           work %.4g J, %s per excavated solid volume"
          % (s["work_J"], "n/a (empty fill)" if math.isnan(epv) else "%.4g kJ/m^3" % (epv * 1e-3)))
    print("  files            %s (%d particle frames; ParaView: %s)"
          % (a.log, s["frames"], a.log.rsplit(".", 1)[0] + ".xmf"))
    if a.bag:
        print("                   %s (rosbag: wrench, fill, energy, joint states, tf, clock)" % a.bag)
    return 0


if __name__ == "__main__":
    sys.exit(main())
