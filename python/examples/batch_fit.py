#!/usr/bin/env python3
"""A researcher's batch (docs/python.md): fit every session in a folder at
several sigma values in a thread pool, score each against its truth, print a
table and the wall time. `--cli` does the same work through the command line
(`trusmesh fit` + `trusmesh eval --json`, one process each), for comparison.

    PYTHONPATH=build/python python3 python/examples/batch_fit.py SESSIONS_DIR --truth TRUTH.stl \\
        [--sigmas 0,0.5,1] [--threads 2] [--cli build/app/trusmesh]
"""
import argparse
import glob
import json
import os
import statistics
import subprocess
import sys
import tempfile
import time
from concurrent.futures import ThreadPoolExecutor

import trusmesh


def through_python(path, sigma, truth):
    f = trusmesh.fit(trusmesh.read_session(path), uncertainty=sigma)
    e = trusmesh.evaluate(f, truth=truth, voxel=0.5)
    return f.report["converged"], e["mean_mm"], e["hausdorff_mm"], e["dice"]


def through_cli(cli, path, sigma, truth):
    with tempfile.TemporaryDirectory() as d:
        out, rep = os.path.join(d, "s.vtp"), os.path.join(d, "r.json")
        subprocess.run([cli, "fit", path, "-o", out, "--report", rep, "--uncertainty", str(sigma)],
                       check=True, capture_output=True)
        ev = subprocess.run([cli, "eval", truth, out, "--json", "--voxel", "0.5"], check=True, capture_output=True, text=True)
        e = json.loads(ev.stdout)
        with open(rep) as r:
            converged = json.load(r)["converged"]
        return converged, e["mean_mm"], e["hausdorff_mm"], e["dice"]


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("sessions")
    ap.add_argument("--truth", required=True)
    ap.add_argument("--sigmas", default="0,0.5,1")
    ap.add_argument("--threads", type=int, default=os.cpu_count())
    ap.add_argument("--cli", help="run through this trusmesh binary instead")
    a = ap.parse_args()
    paths = sorted(glob.glob(os.path.join(a.sessions, "*.json")))
    sigmas = [float(s) for s in a.sigmas.split(",")]
    jobs = [(p, s) for p in paths for s in sigmas]
    if not jobs:
        sys.exit(f"error: {a.sessions}: no *.json sessions")
    t0 = time.perf_counter()
    with ThreadPoolExecutor(a.threads) as pool:
        if a.cli:
            rows = list(pool.map(lambda j: through_cli(a.cli, j[0], j[1], a.truth), jobs))
        else:
            rows = list(pool.map(lambda j: through_python(j[0], j[1], a.truth), jobs))
    wall = time.perf_counter() - t0
    print("| sigma (mm) | fits | converged | mean (mm) | Hausdorff (mm) | Dice |")
    print("|---:|---:|---:|---:|---:|---:|")
    for s in sigmas:
        r = [row for (p, sj), row in zip(jobs, rows) if sj == s]
        print(f"| {s:g} | {len(r)} | {sum(x[0] for x in r)} | {statistics.mean(x[1] for x in r):.3f} | "
              f"{statistics.mean(x[2] for x in r):.2f} | {statistics.mean(x[3] for x in r):.4f} |")
    print(f"{len(jobs)} fits and scores in {wall:.1f} s ({'CLI' if a.cli else 'Python'}, {a.threads} threads)")


if __name__ == "__main__":
    main()
