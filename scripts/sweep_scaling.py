#!/usr/bin/env python3
"""The sweep's scale figures: the quick sweep (`sss sweep --quick`), from nothing, on a local Dask
cluster of 1, 2 and 4 worker processes (or the counts given), one after the other in one run, with
each wall time and its speed-up over the single worker's. The wall time includes what does not
spread over workers: starting the cluster and the one reference render that every configuration
shares. Each run starts in an empty folder, so nothing is reused from another.

Writes DIR/scaling.json and DIR/scaling.md.

Usage: sweep_scaling.py SSS DIR [--workers 1,2,4] [--resources] [--only REGEX]
"""
import argparse
import os
import re
import shutil
import subprocess
import sys
import time

from flow import files


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("sss")
    parser.add_argument("out")
    parser.add_argument("--workers", default="1,2,4")
    parser.add_argument("--resources", action="store_true", help="also synthesise every design (sss sweep --resources)")
    parser.add_argument("--only", default="", metavar="REGEX", help="a subset of the configurations (sss sweep --only)")
    args = parser.parse_args()
    try:
        counts = [int(n) for n in args.workers.split(",")]
    except ValueError:
        counts = []
    if not counts or min(counts) < 1:
        print("sweep_scaling: --workers %s: expected counts of at least 1, separated by commas" % args.workers, file=sys.stderr)
        sys.exit(2)
    os.makedirs(args.out, exist_ok=True)
    rows = []
    for workers in counts:
        directory = os.path.join(args.out, "workers_%d" % workers)
        shutil.rmtree(directory, ignore_errors=True)
        command = [args.sss, "sweep", "--quick", "--jobs", str(workers), "--out", directory]
        if args.only:
            command += ["--only", args.only]
        if args.resources:
            command.append("--resources")
        print("sweep_scaling: %d worker(s): %s" % (workers, " ".join(command)), flush=True)
        start = time.time()
        done = subprocess.run(command, capture_output=True, text=True)
        wall = time.time() - start
        if done.returncode != 0:
            sys.exit("sweep_scaling: %s failed: %s" % (" ".join(command), done.stderr.strip()[-2000:]))
        tasks = len(re.findall(r"^sweep: \[\d+/\d+\]", done.stdout, re.M))
        rows.append({"workers": workers, "wall_s": wall, "tasks": tasks})
        print("sweep_scaling: %d worker(s): %.1f s for %d tasks" % (workers, wall, tasks), flush=True)
    serial = next((r["wall_s"] for r in rows if r["workers"] == 1), rows[0]["wall_s"])
    for row in rows:
        row["speedup"] = serial / row["wall_s"]
    files.write_json(os.path.join(args.out, "scaling.json"), {"cpus": os.cpu_count(), "resources": args.resources, "runs": rows})
    lines = ["| workers | tasks (renders and designs) | wall time | speed-up over 1 worker |", "|---|---|---|---|"]
    lines += ["| %d | %d | %.1f s | %.2fx |" % (r["workers"], r["tasks"], r["wall_s"], r["speedup"]) for r in rows]
    table = "\n".join(lines) + "\n"
    files.write_text(os.path.join(args.out, "scaling.md"), "# The quick sweep on 1 to N local Dask workers\n\n"
                     "This machine: %d CPUs; %s. Each run from an empty folder, one after the other.\n\n"
                     % (os.cpu_count(), "renders and designs (--resources)" if args.resources else "renders") + table)
    print(table + "sweep_scaling: wrote %s/scaling.json and scaling.md" % args.out)


if __name__ == "__main__":
    main()
