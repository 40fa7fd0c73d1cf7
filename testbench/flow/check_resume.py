#!/usr/bin/env python3
"""Kill -9 and resume: a long command (sweep, fit or hls) is killed, with its whole process group
(XLS, Yosys, Verilator, the renders), at points drawn from a fixed seed, started again in the same
folder until it finishes, and its results must then be those of a run that was never interrupted:
results.csv / fit_report.json / hls_report.json (and the same Verilog), less only the fields
that measure time. No
temporary of a killed writer may be left behind (neither in the folder nor, for hls, in the cache
of tool runs the killed runs wrote into). For sweep and fit, cache entries are then damaged
(a flipped byte, a truncated file); the next run must say so, rebuild them and give the same
results again.

Each run works in its own folder with the same relative paths, so the command lines recorded in
the reports are the same too.

Usage: check_resume.py SSS sweep|fit|hls WORKDIR [--seed N] [--kills K]
"""
import argparse
import csv
import difflib
import io
import json
import os
import random
import re
import shutil
import signal
import subprocess
import sys
import time

COMMANDS = {
    # Three renders and two designs: table sizes 32 and 64 at mapping r, and the fixed-mode default.
    "sweep": ["sweep", "--quick", "--resources", "--jobs", "2", "--out", "sweep",
              "--only", "^mode-float_table_mapping-r_table_size-(32|64)$|^mode-fixed_profile-default$"],
    "fit": ["fit", "--max-error", "0.03", "--width", "32", "--height", "32", "--out", "fit", "--design-cache", "cache"],
    "hls": ["hls", "--no-ecp5", "--vectors", "200", "--width", "32", "--height", "32", "--out", "hls"],
}
# Fields that measure time (or hold a run's messages): all that may differ between two runs.
TIMING_COLUMNS = {"pass2_ms"}
TIMING_KEYS = {"timings_s", "seconds", "messages"}  # and every "..._ms"
PARTIAL = re.compile(r"\.partial\d{1,9}(\.|$)")


def fail(message):
    print("check_resume: FAILED: " + message, flush=True)
    sys.exit(1)


def launch(sss, what, cwd):
    environment = dict(os.environ)
    if what == "hls":
        # The flow's own tools are what is killed here, so its runs do not take them from the
        # suite's cache of tool runs (scripts/flow/tool_cache.py): each folder has a cache of its
        # own, cold, that the killed runs write into and the resumed ones read back.
        environment["SSS_TOOL_CACHE"] = os.path.join(cwd, "tool_cache")
    return subprocess.Popen([sss] + COMMANDS[what], cwd=cwd, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True,
                            env=environment, start_new_session=True)  # its own process group: the kill reaches every child


def finish(process, what, cwd):
    output, _ = process.communicate()
    if process.returncode != 0:
        fail("%s in %s exited with %d:\n%s" % (what, cwd, process.returncode, output[-3000:]))
    return output


def without_timing(value):
    if isinstance(value, dict):
        return {k: without_timing(v) for k, v in value.items() if k not in TIMING_KEYS and not k.endswith("_ms")}
    if isinstance(value, list):
        return [without_timing(v) for v in value]
    return value


def results(what, cwd):
    """What the command's results are, less the fields that measure time."""
    if what == "sweep":
        rows = list(csv.DictReader(io.StringIO(open(os.path.join(cwd, "sweep", "results.csv")).read())))
        return [{k: v for k, v in row.items() if k not in TIMING_COLUMNS} for row in rows]
    if what == "fit":
        return without_timing(json.load(open(os.path.join(cwd, "fit", "fit_report.json"))))
    # The report, and the digests of the Verilog and the schema from the folder's SHA256SUMS (not
    # flow.json's: it records how long the front end's frame took).
    digests = [line for line in open(os.path.join(cwd, "hls", "SHA256SUMS")).read().splitlines()
               if line.endswith(".v") or line.endswith("pipeline.json")]
    return {"hls_report.json": without_timing(json.load(open(os.path.join(cwd, "hls", "hls_report.json")))),
            "SHA256SUMS": digests}


def compare(what, expected, cwd, when):
    got = results(what, cwd)
    if got == expected:
        return
    text = lambda v: json.dumps(v, indent=1, sort_keys=True).splitlines()
    diff = "\n".join(list(difflib.unified_diff(text(expected), text(got), "uninterrupted", when, lineterm=""))[:60])
    fail("%s: the results %s differ from the uninterrupted run's:\n%s" % (what, when, diff))


def leftovers(cwd):
    return [os.path.join(root, n) for root, folders, names in os.walk(cwd) for n in folders + names if PARTIAL.search(n)]


def damage(what, cwd):
    """Damages cache entries of a finished run: a flipped byte in a design's report, a truncated
    image of a render; returns what the next run must say it rebuilt."""
    if what == "sweep":
        designs = sorted(os.listdir(os.path.join(cwd, "sweep", "designs")))
        runs = sorted(os.listdir(os.path.join(cwd, "sweep", "runs")))
        targets = [os.path.join(cwd, "sweep", "designs", designs[0], "hls_report.json"),
                   os.path.join(cwd, "sweep", "runs", runs[0], "sss.exr"),
                   os.path.join(cwd, "sweep", "reference", "compare_reference", "beauty.exr")]
    else:  # fit: both of its cached designs
        cache = os.path.join(cwd, "cache")
        targets = [os.path.join(cache, entry, "hls_report.json") for entry in sorted(os.listdir(cache))]
    for i, path in enumerate(targets):
        data = bytearray(open(path, "rb").read())
        if i % 2 == 0:  # one byte changed in the middle, length kept
            middle = len(data) // 2
            data[middle] = ord("7") if data[middle] != ord("7") else ord("8")
        else:
            data = data[: len(data) // 2]
        open(path, "wb").write(bytes(data))
    return [os.path.dirname(p) for p in targets]


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("sss")
    parser.add_argument("what", choices=sorted(COMMANDS))
    parser.add_argument("workdir")
    parser.add_argument("--seed", type=int, default=13)
    parser.add_argument("--kills", type=int, default=2)
    args = parser.parse_args()
    sss = os.path.abspath(args.sss)
    shutil.rmtree(args.workdir, ignore_errors=True)
    straight, resumed = os.path.join(args.workdir, "uninterrupted"), os.path.join(args.workdir, "resumed")
    os.makedirs(straight)
    os.makedirs(resumed)

    started = time.time()
    finish(launch(sss, args.what, straight), args.what, straight)
    duration = time.time() - started
    expected = results(args.what, straight)
    print("check_resume: %s uninterrupted: %.0f s" % (args.what, duration), flush=True)

    rng = random.Random(args.seed)
    for attempt in range(1, args.kills + 1):
        delay = rng.uniform(0.1, 0.9) * duration
        process = launch(sss, args.what, resumed)
        try:
            process.wait(timeout=delay)
            finish(process, args.what, resumed)
            print("check_resume: attempt %d finished before its kill at %.0f s" % (attempt, delay), flush=True)
        except subprocess.TimeoutExpired:
            os.killpg(process.pid, signal.SIGKILL)
            process.communicate()
            print("check_resume: attempt %d killed (-9, its whole process group) at %.0f s" % (attempt, delay), flush=True)
    started = time.time()
    finish(launch(sss, args.what, resumed), args.what, resumed)
    print("check_resume: %s resumed to the end in %.0f s" % (args.what, time.time() - started), flush=True)
    compare(args.what, expected, resumed, "after %d kills and a resume" % args.kills)
    left = leftovers(resumed)
    if left:
        fail("temporaries of killed writers left behind: " + ", ".join(left[:5]))

    if args.what in ("sweep", "fit"):
        damaged = damage(args.what, resumed)
        output = finish(launch(sss, args.what, resumed), args.what, resumed)
        for entry in damaged:
            if not re.search(re.escape(entry.split(resumed + os.sep, 1)[1]) + r"\S* cannot be trusted", output):
                fail("the damaged cache entry %s was not reported as such; the run said:\n%s" % (entry, output[-3000:]))
        compare(args.what, expected, resumed, "after damaged cache entries were rebuilt")
        print("check_resume: %d damaged cache entries found, rebuilt, the same results" % len(damaged), flush=True)
    print("check_resume: %s: the same results after %d kills (seed %d) as uninterrupted" % (args.what, args.kills, args.seed))


if __name__ == "__main__":
    main()
