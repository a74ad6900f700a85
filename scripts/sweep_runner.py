#!/usr/bin/python3
"""sweep_runner - runs independent soil_dem command lines, locally or on a Dask cluster.

One runner for every sweep of the project (`soil_dem calibrate`, bench/bucket_study,
scripts/calibration_sweep.py): each job is a command line (argv, argv[0] an absolute path that
exists on every worker) and a log file that gets its stdout and stderr; the answer is its exit
code and wall time. The jobs write their own outputs (their --out folders), so with Dask the
folders must be on a file system every worker sees (docs/calibration.md).

  sweep_runner.py --jobs-file JOBS.json --results RESULTS [--scheduler ADDR | --local N]

JOBS.json: [{"argv": [...], "log": "path"}, ...]; RESULTS: one line "index exit_code wall_s" per
job, in job order. From Python: LocalRunner(n).run(jobs) or DaskRunner(addr).run(jobs).
"""
import argparse
import concurrent.futures
import json
import os
import subprocess
import sys
import time


def run_job(argv, log):
    """Runs one command line; returns (exit_code, wall_s). 127 when it cannot start."""
    d = os.path.dirname(log)
    if d:
        os.makedirs(d, exist_ok=True)
    t0 = time.time()
    with open(log, "w") as f:
        try:
            rc = subprocess.run(argv, stdout=f, stderr=subprocess.STDOUT).returncode
        except OSError as e:
            f.write("sweep_runner: cannot start %s: %s\n" % (argv[0], e))
            rc = 127
    # A job killed by signal n reads 128 + n, like a shell (and the C++ local pool).
    if rc < 0:
        rc = 128 - rc
    return rc, time.time() - t0


class LocalRunner:
    """At most n jobs at once, as child processes of this one (threads only wait on them)."""

    def __init__(self, n=1):
        self.n = max(1, int(n))

    def run(self, jobs):
        with concurrent.futures.ThreadPoolExecutor(self.n) as pool:
            futures = [pool.submit(run_job, j["argv"], j["log"]) for j in jobs]
            return [f.result() for f in futures]


class DaskRunner:
    """Each job a task on the workers of a distributed scheduler (python3-distributed)."""

    def __init__(self, address):
        import cloudpickle
        from distributed import Client  # only needed here: the local runner works without Dask
        # Workers on other machines need not have this file: run_job travels by value.
        cloudpickle.register_pickle_by_value(sys.modules[__name__])
        self.client = Client(address, timeout=30)

    def run(self, jobs):
        # pure=False: two identical command lines are still two runs (their logs differ anyway).
        futures = [self.client.submit(run_job, j["argv"], j["log"], pure=False) for j in jobs]
        return self.client.gather(futures)

    def close(self):
        self.client.close()


def runner_for(scheduler=None, local=1):
    return DaskRunner(scheduler) if scheduler else LocalRunner(local)


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--jobs-file", required=True)
    ap.add_argument("--results", required=True)
    g = ap.add_mutually_exclusive_group()
    g.add_argument("--scheduler", help="Dask scheduler address, e.g. tcp://10.0.0.2:8786")
    g.add_argument("--local", type=int, default=1, help="local processes at once (default 1)")
    a = ap.parse_args()
    with open(a.jobs_file) as f:
        jobs = json.load(f)
    for k, j in enumerate(jobs):
        if not isinstance(j.get("argv"), list) or not j["argv"] or not isinstance(j.get("log"), str):
            sys.exit("sweep_runner: %s: job %d needs a non-empty argv list and a log path" % (a.jobs_file, k))
    try:
        runner = runner_for(a.scheduler, a.local)
    except OSError as e:
        sys.exit("sweep_runner: cannot reach the Dask scheduler %s: %s" % (a.scheduler, e))
    results = runner.run(jobs)
    if isinstance(runner, DaskRunner):
        runner.close()
    with open(a.results, "w") as f:
        for k, (rc, wall) in enumerate(results):
            f.write("%d %d %.6f\n" % (k, rc, wall))


if __name__ == "__main__":
    main()
