#!/usr/bin/env python3
"""dig_window - the dig figures of several runs of one dig over their common simulated time.

A run that has not reached its end (the full-size reference dig runs for hours) still compares
with the others over the time all of them have simulated. From each run's timeseries.csv (the
tool columns of `soil_dem run`), up to T = the earliest last row (or --until):
  draft RMS    RMS of the horizontal force magnitude over the rows where the tool carries load
  draft mean   mean of that magnitude over the same rows
  draft peak   largest horizontal magnitude of the rows' mean wrench (the mean since the row before)
  vertical peak  largest |fz| of the rows' mean wrench
  fill, work   at T
The first run is the reference; the others are printed with their difference from it, in %.

  scripts/dig_window.py REF_DIR OTHER_DIR... [--names a,b,...] [--until T] [--tool bucket]
"""
import argparse
import csv
import math
import os
import sys


def figures(folder, tool, until):
    path = os.path.join(folder, "timeseries.csv")
    p = "tool.%s." % tool
    rms = mean = peak = vpeak = 0.0
    loaded = 0
    last = None
    with open(path) as f:
        for row in csv.DictReader(f):
            t = float(row["time_s"])
            if t > until + 1e-9:
                break
            h = math.hypot(float(row[p + "fx_N"]), float(row[p + "fy_N"]))
            if h > 0:
                rms += h * h
                mean += h
                loaded += 1
            peak = max(peak, math.hypot(float(row[p + "mean_fx_N"]), float(row[p + "mean_fy_N"])))
            vpeak = max(vpeak, abs(float(row[p + "mean_fz_N"])))
            last = row
    if last is None:
        raise SystemExit("dig_window: %s has no rows up to t = %g s" % (path, until))
    return {
        "t_s": float(last["time_s"]),
        "draft_rms_N": math.sqrt(rms / loaded) if loaded else 0.0,
        "draft_mean_N": mean / loaded if loaded else 0.0,
        "draft_peak_N": peak,
        "vertical_peak_N": vpeak,
        "fill_kg": float(last[p + "fill_mass_kg"]),
        "work_J": float(last[p + "work_J"]),
    }


def last_time(folder):
    t = 0.0
    with open(os.path.join(folder, "timeseries.csv")) as f:
        for row in csv.DictReader(f):
            t = float(row["time_s"])
    return t


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("runs", nargs="+", help="output folders; the first is the reference")
    ap.add_argument("--names", help="comma-separated names for the table (default: the folders)")
    ap.add_argument("--until", type=float, help="s; default: the earliest last row of the runs")
    ap.add_argument("--tool", default="bucket")
    a = ap.parse_args(argv)
    names = a.names.split(",") if a.names else a.runs
    if len(names) != len(a.runs):
        raise SystemExit("dig_window: %d names for %d runs" % (len(names), len(a.runs)))
    until = a.until if a.until is not None else min(last_time(r) for r in a.runs)
    rows = [figures(r, a.tool, until) for r in a.runs]
    keys = ["draft_rms_N", "draft_mean_N", "draft_peak_N", "vertical_peak_N", "fill_kg", "work_J"]
    print("figures up to t = %.4g s (timeseries rows)" % until)
    print("| run | " + " | ".join(keys) + " |")
    print("|---" * (len(keys) + 1) + "|")
    ref = rows[0]
    for name, row in zip(names, rows):
        cells = []
        for k in keys:
            if row is ref:
                cells.append("%.5g" % row[k])
            else:
                cells.append("%+.1f %%" % ((row[k] - ref[k]) / ref[k] * 100) if ref[k] else "n/a")
        print("| %s | %s |" % (name, " | ".join(cells)))
    return 0


if __name__ == "__main__":
    sys.exit(main())
