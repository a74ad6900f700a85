"""dig_compare - the dig figures of a `soil_dem run` output folder, for comparing runs.

Used by bench/presets and bench/tradeoff: read_run(folder, log_text) gives the figures of the
first tool (draft RMS over the samples with load, draft mean in the soil, draft peak of 0.01 s
means, vertical peak, final fill mass, work, energy per excavated solid volume) and the run's
size (particles, steps, dt, simulated time, main-phase wall time) from its printed summary.
"""
import csv
import math
import os
import re

import yaml

FIGURES = ["draft_rms_N", "draft_mean_N", "draft_peak_N", "vertical_peak_N", "fill_kg", "work_J",
           "energy_per_volume_J_m3"]


def draft_rms(timeseries, tool):
    """RMS of the horizontal force magnitude over the samples where the tool carries load."""
    fx, fy = "tool.%s.fx_N" % tool, "tool.%s.fy_N" % tool
    total, n = 0.0, 0
    with open(timeseries) as f:
        for row in csv.DictReader(f):
            h2 = float(row[fx]) ** 2 + float(row[fy]) ** 2
            if h2 > 0:
                total += h2
                n += 1
    return math.sqrt(total / n) if n else 0.0


def read_run(out, log_text):
    m = re.search(r"simulated\s+([0-9.eE+-]+) s in (\d+) steps of ([0-9.eE+-]+) s", log_text)
    particles = re.search(r"particles\s+(\d+)", log_text)
    wall = re.search(r"wall time\s+([0-9.eE+-]+) s", log_text)
    overlap = re.search(r"max overlap/R\* ([0-9.eE+-]+)", log_text)
    with open(os.path.join(out, "dig_summary.yaml")) as f:
        tool, d = next(iter(yaml.safe_load(f)["tools"].items()))
    return {
        "particles": int(particles.group(1)),
        "simulated_s": float(m.group(1)),
        "steps": int(m.group(2)),
        "dt_s": float(m.group(3)),
        "main_wall_s": float(wall.group(1)),
        "max_overlap_ratio": float(overlap.group(1)) if overlap else float("nan"),
        "draft_rms_N": draft_rms(os.path.join(out, "timeseries.csv"), tool),
        "draft_mean_N": d["draft_mean_in_soil_N"],
        "draft_peak_N": d["draft_peak_interval_N"],
        "vertical_peak_N": d["vertical_peak_step_N"],
        "fill_kg": d["fill_mass_kg"],
        "work_J": d["work_J"],
        "energy_per_volume_J_m3": d["energy_per_solid_volume_J_m3"],
    }


def error_percent(row, ref, key):
    return (row[key] - ref[key]) / ref[key] * 100 if ref[key] else float("nan")
