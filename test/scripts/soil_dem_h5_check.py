#!/usr/bin/env python3
"""Checks that scripts/soil_dem_h5.py reads a frames file of `soil_dem run` and a log of
soil_dem_node alike, and that the scripts built on it read them. Run by the gtest
LogLayout.PythonReaderReadsBothFiles (test/engine/log_layout_test.cpp), which writes the files:

    /usr/bin/python3 test/scripts/soil_dem_h5_check.py CLI_FRAMES.h5 NODE_LOG.h5 PLOT_DIR

Prints each failed check and exits 1 if any failed; the last line is "soil_dem_h5_check: ok" when
none did.
"""
import os
import subprocess
import sys

import numpy as np

SCRIPTS = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "scripts")
sys.path.insert(0, SCRIPTS)
import soil_dem_h5  # noqa: E402

failures = []


def check(ok, what):
    if not ok:
        failures.append(what)
        print("FAILED: %s" % what)


def script(name, *args):
    p = subprocess.run([sys.executable, os.path.join(SCRIPTS, name)] + list(args), capture_output=True, text=True)
    return p.returncode, p.stdout + p.stderr


def columns(a):
    return (a.ndim, a.shape[1] if a.ndim == 2 else 0, a.dtype.kind, a.dtype.itemsize)


def main(cli_path, node_path, plot_dir):
    cli, node = soil_dem_h5.open(cli_path), soil_dem_h5.open(node_path)
    check(cli.kind == "frames", "the CLI's file reads as frames, not %r" % cli.kind)
    check(node.kind == "node log", "the node's log reads as a node log, not %r" % node.kind)
    check(sorted(cli.attrs) == sorted(node.attrs), "root attributes differ: %s" %
          sorted(set(cli.attrs) ^ set(node.attrs)))
    check(cli.attrs.get("format") == node.attrs.get("format") == "soil_dem frames 1", "frames format")
    check(cli.log_attrs == {} and node.log_attrs.get("format") == "soil_dem node log 1", "/log attributes")

    for run in (cli, node):
        check(run.frame_count >= 2, "%s: %d frames" % (run.path, run.frame_count))
        check(bool(np.all(np.diff(run.frame_times) > 0)), "%s: frame times do not increase" % run.path)
        f = run.frame(run.frame_count - 1)
        n = f["position"].shape[0]
        check(n > 0 and f["position"].shape == (n, 3) and f["radius"].shape == (n,),
              "%s: last frame's particles" % run.path)
        check(abs(f["time_s"] - run.frame_times[-1]) < 1e-12, "%s: frame time" % run.path)
        check(run.tools == ["bucket"], "%s: tools %s" % (run.path, run.tools))

    a, b = cli.tool_series(), node.tool_series("bucket")
    check(sorted(a) == sorted(b), "tool series datasets differ: %s" % sorted(set(a) ^ set(b)))
    check(a.units == b.units, "tool series units differ")
    check(len(a) >= 20 and "mean_force" in a and "fill_bulk_volume" in a and "power" in a,
          "tool series datasets: %s" % sorted(a))
    for name in set(a) & set(b):
        check(columns(a[name]) == columns(b[name]), "tool series %s: %s vs %s" %
              (name, columns(a[name]), columns(b[name])))
    for run, s in ((cli, a), (node, b)):
        rows = int(s.attrs["row_count"])
        check(rows >= 2 and all(len(v) == rows for v in s.values()), "%s: series rows against row_count" % run.path)
        check(bool(np.allclose(np.linalg.norm(s["orientation"], axis=1), 1.0)), "%s: unit quaternions" % run.path)
    check(b.attrs.get("world_frame") and b.attrs.get("body_frame") == "bucket", "node series frame names")

    sa, sb = cli.surface(), node.surface("bucket")
    check(sa is not None and sb is not None, "both files hold the bucket's surface")
    if sa is not None and sb is not None:
        check(sorted(sa) == sorted(sb) and sa.units == sb.units, "surface datasets or units differ")
        check(len(sb["normal_stress_Pa"]) == len(sb["triangles"]) > 0, "surface: one value per triangle")

    check(cli.joint_series() is None and len(cli.resets) == 0, "the CLI's file has no joint series or resets")
    j = node.joint_series()
    check(j is not None and sorted(j) == ["effort", "position", "time", "velocity"], "node joint series")
    if j is not None:
        check(np.array_equal(j["time"], b["time"]), "joint rows at the tool series' times")
        check(j["position"].shape == (len(b["time"]), len(node.joint_names)) == j["effort"].shape,
              "joint series columns: one per joint (%s)" % node.joint_names)
        check(j.units["effort"].startswith("N m"), "effort units")
    check(len(node.resets) == 1, "one reset in the node's log")

    # The scripts on it, with the command lines the docs give.
    rc, out = script("soil_dem_log.py", node_path)
    check(rc == 0 and "draft force      peak per step" in out and "final fill" in out, "soil_dem_log.py: " + out)
    rc, out = script("soil_dem_log.py", cli_path)
    check(rc == 1 and "not a node log" in out, "soil_dem_log.py refuses a frames file: " + out)
    for run in (cli, node):
        rc, out = script("read_frames.py", run.path)
        check(rc == 0 and ("frames:    %d" % run.frame_count) in out and "last frame: z range" in out,
              "read_frames.py %s: %s" % (run.path, out))
        rc, out = script("soil_dem_h5.py", run.path)
        check(rc == 0 and "tool bucket: %d rows" % len(run.tool_series()["time"]) in out,
              "soil_dem_h5.py %s: %s" % (run.path, out))
    out_dir = os.path.join(plot_dir, "node")
    rc, out = script("plot_log.py", node_path, "--out", out_dir)
    check(rc == 0 and all(os.path.getsize(os.path.join(out_dir, n)) > 1000
                          for n in ("dig_wrench.png", "dig_fill.png", "dig_energy.png")), "plot_log.py: " + out)
    out_dir = os.path.join(plot_dir, "cli")
    rc, out = script("plot_run.py", cli_path, "--out", out_dir)
    check(rc == 0 and all(os.path.getsize(os.path.join(out_dir, n)) > 1000
                          for n in ("bucket_forces.png", "bucket_fill.png", "bucket_work.png")), "plot_run.py: " + out)

    if failures:
        print("soil_dem_h5_check: %d failed" % len(failures))
        return 1
    print("soil_dem_h5_check: ok (%s, %s)" % (cli_path, node_path))
    return 0


if __name__ == "__main__":
    if len(sys.argv) != 4:
        print(__doc__.strip(), file=sys.stderr)
        sys.exit(2)
    sys.exit(main(*sys.argv[1:]))
