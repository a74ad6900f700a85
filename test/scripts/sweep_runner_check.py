#!/usr/bin/python3
"""sweep_runner_check CLI SOURCE_DIR WORK_DIR: the Dask runner on a local cluster of two workers
gives the same answers as the local runner: two `soil_dem check` jobs (and a failing one) through
scripts/sweep_runner.py, then the same short `soil_dem calibrate` through --jobs 2 and through
--scheduler, whose histories must be identical (the runs are deterministic). Prints
"sweep_runner_check: ok"."""
import csv
import os
import subprocess
import sys


def fail(msg):
    sys.exit("sweep_runner_check: " + msg)


def history(path):
    with open(path) as f:
        rows = list(csv.DictReader(f))
    # wall time differs between runs; everything else must not
    return [{k: v for k, v in r.items() if k != "wall_s"} for r in rows]


def main():
    cli, src, work = sys.argv[1:4]
    sys.path.insert(0, os.path.join(src, "scripts"))
    import sweep_runner
    from distributed import LocalCluster

    os.makedirs(work, exist_ok=True)
    scenes = [os.path.join(src, "config", "scenes", s) for s in ("settle.yaml", "biaxial_sand.yaml")]
    jobs = lambda tag: [{"argv": [cli, "check", s], "log": os.path.join(work, tag, "%d.log" % k)}
                        for k, s in enumerate(scenes + [os.path.join(src, "no_such_scene.yaml")])]
    local = sweep_runner.LocalRunner(2).run(jobs("local"))
    cluster = LocalCluster(n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None)
    try:
        if len(cluster.workers) != 2:
            fail("the local cluster has %d workers, not 2" % len(cluster.workers))
        dask = sweep_runner.DaskRunner(cluster.scheduler_address)
        remote = dask.run(jobs("dask"))
        dask.close()
        codes = [r[0] for r in local], [r[0] for r in remote]
        if codes[0] != codes[1] or codes[0][:2] != [0, 0] or codes[0][2] != 2:
            fail("exit codes local %s, Dask %s (expected [0, 0, 2] from both)" % codes)
        for k in range(3):
            a = open(os.path.join(work, "local", "%d.log" % k)).read()
            b = open(os.path.join(work, "dask", "%d.log" % k)).read()
            if a != b or not a:
                fail("job %d: the Dask log differs from the local one:\n%s\n---\n%s" % (k, a, b))

        targets = os.path.join(work, "targets.yaml")
        with open(targets, "w") as f:
            f.write("scene: %s\ntest: biaxial\nset:\n" % scenes[1])
            for s in ("particles.0.random.count=200", "walls.0.box.max=[0.018,0.018,0.018]",
                      "particles.0.random.region.box.max=[0.0168,0.0168,0.0168]",
                      "labtest.confining_pressures=[100e3]", "labtest.max_axial_strain=0.03",
                      "labtest.record_strain_interval=0.002", "labtest.axial_strain_rate=2"):
                f.write("  - %s\n" % s)
            f.write("parameters: [{name: mu, key: interactions.0.friction, min: 0.2, max: 0.6}]\n"
                    "targets: [{property: phi_peak_deg, value: 31, tolerance: 0.01}]\n"
                    "optimiser: {max_evaluations: 3}\n")
        hist = []
        for tag, opt in (("cal_local", ["--jobs", "2"]), ("cal_dask", ["--scheduler", cluster.scheduler_address])):
            out = os.path.join(work, tag)
            r = subprocess.run([cli, "calibrate", targets, "--out", out] + opt, capture_output=True, text=True)
            # 0.01 deg cannot be met in 3 evaluations: exit 4, a history and no result
            if r.returncode not in (0, 4):
                fail("calibrate %s: exit %d\n%s%s" % (" ".join(opt), r.returncode, r.stdout, r.stderr))
            hist.append(history(os.path.join(out, "calibration_history.csv")))
        if len(hist[0]) != 3 or hist[0] != hist[1]:
            fail("calibration histories differ:\nlocal %s\nDask  %s" % hist)
    finally:
        cluster.close()
    print("sweep_runner_check: ok (%d check jobs and a 3-evaluation calibration on 2 Dask workers)" % len(local))


if __name__ == "__main__":
    main()
