#!/usr/bin/env python3
"""The designs `sss fit` measures (the fitted one and the generic one), synthesised as Dask tasks
(flow/cluster.py): each `sss hls` without co-simulation or place and route into a temporary
beside its cache entry, which becomes the entry only when its SHA256SUMS vouches for every file.
A design is one task under its entry's name, so a cluster that serves several fits builds it once.

JOBS is a JSON list of {"entry": cache folder, "args": the `sss hls` options}. Exits 1, naming
the design, when one fails.

Usage: fit_designs.py SSS JOBS [--jobs N] [--scheduler ADDRESS]
"""
import argparse
import json
import os
import shutil
import sys

from flow import cluster, files


def synthesise(sss, entry, args):
    partial = files.partial_path(entry)
    shutil.rmtree(partial, ignore_errors=True)
    done = cluster.run_command([sss, "hls"] + args + ["--out", partial])
    if done.returncode != 0:
        raise RuntimeError("sss hls %s failed: %s" % (" ".join(args), "".join(done.stderr.strip().splitlines()[-1:])))
    problem = files.manifest_problem(partial)
    if problem:
        raise RuntimeError("%s: the HLS flow left no complete result (%s)" % (partial, problem))
    shutil.rmtree(entry, ignore_errors=True)
    os.rename(partial, entry)
    return entry


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("sss")
    parser.add_argument("jobs_file")
    parser.add_argument("--jobs", type=int, default=2, help="worker processes of the local cluster")
    parser.add_argument("--scheduler", metavar="ADDRESS", help="a running Dask scheduler (tcp://host:8786) instead")
    args = parser.parse_args()
    jobs = json.load(open(args.jobs_file))
    client = cluster.connect(args.scheduler, args.jobs, "fit")
    failed = []
    try:
        tasks = [("design-" + os.path.basename(job["entry"]), synthesise, (args.sss, job["entry"], job["args"])) for job in jobs]
        for key, _, error in cluster.run_tasks(client, tasks, "fit"):
            if error:
                failed.append("%s: %s" % (key, error))
    finally:
        cluster.close(client)
    if failed:
        print("fit: %d design(s) failed: %s" % (len(failed), "; ".join(failed)), file=sys.stderr)
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
