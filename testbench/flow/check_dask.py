#!/usr/bin/env python3
"""The sweep on Dask (scripts/flow/cluster.py), on loopback:

1. a worker process killed (SIGKILL) in the middle of a render: its render dies with it, the
   task runs again on another worker, and results.csv is the one a single-worker run writes
   (every column but the pass-2 time, which is a measurement);
2. a task that fails for a reason of its own (fixed mode on a scene whose STL the profile cannot
   hold) is recorded in results.csv with its message, attempted once, the other tasks finish and
   the sweep exits 1;
3. a scheduler that cannot be reached is refused with exit status 2, naming it;
4. a cluster started by hand (scripts/dask_node.sh, a scheduler and a worker on loopback) gives
   the results of the local one.

Usage: check_dask.py SSS WORKDIR [--seed N]
"""
import argparse
import csv
import io
import json
import os
import random
import shutil
import signal
import subprocess
import sys
import time

ONLY = "table_mapping-r_table_size-|stl_size-(256|1024)$"


def sweep(sss, out, *extra):
    return [sss, "sweep", "--quick", "--out", out] + list(extra)


def results(path):
    rows = list(csv.DictReader(io.StringIO(open(path).read())))
    for row in rows:
        row.pop("pass2_ms")
    return rows


def processes():
    """{pid: (ppid, command line)} of this machine's live processes (not zombies: a killed
    process whose parent died waits for init to reap it)."""
    table = {}
    for pid in os.listdir("/proc"):
        if not pid.isdigit():
            continue
        try:
            command = open("/proc/%s/cmdline" % pid, "rb").read().split(b"\0")
            state, ppid = open("/proc/%s/stat" % pid).read().rsplit(")", 1)[1].split()[:2]
        except (OSError, IndexError, ValueError):
            continue
        if state == "Z":
            continue
        table[int(pid)] = (int(ppid), [c.decode(errors="replace") for c in command if c])
    return table


def renders_of(out):
    return {pid: ppid for pid, (ppid, command) in processes().items()
            if "render" in command and any(c.startswith(os.path.join(out, "runs")) for c in command)}


def fail(message, log=""):
    print("check_dask: " + message)
    if log:
        print(log[-4000:])
    sys.exit(1)


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("sss")
    parser.add_argument("work")
    parser.add_argument("--seed", type=int, default=14)
    args = parser.parse_args()
    rng = random.Random(args.seed)
    shutil.rmtree(args.work, ignore_errors=True)
    os.makedirs(args.work)
    serial, killed = os.path.join(args.work, "serial"), os.path.join(args.work, "killed")

    # 1. One worker, then three with one of them killed in the middle of a render.
    done = subprocess.run(sweep(args.sss, serial, "--only", ONLY, "--jobs", "1"), capture_output=True, text=True)
    if done.returncode != 0:
        fail("the single-worker sweep failed", done.stdout + done.stderr)
    log = open(os.path.join(args.work, "killed.log"), "w+")
    running = subprocess.Popen(sweep(args.sss, killed, "--only", ONLY, "--jobs", "3"), stdout=log, stderr=subprocess.STDOUT)
    victim = None
    deadline = time.time() + 300
    while victim is None and running.poll() is None and time.time() < deadline:
        renders = renders_of(killed)
        if renders:
            time.sleep(rng.uniform(0.1, 0.5))  # somewhere in the middle of the render
            render, worker = rng.choice(sorted(renders.items()))
            if os.path.exists("/proc/%d" % render):
                os.kill(worker, signal.SIGKILL)
                victim = (render, worker)
        time.sleep(0.05)
    if victim is None:
        fail("no render of the three-worker sweep was seen running")
    # The render dies with its worker (PR_SET_PDEATHSIG), so nothing writes into a run unowned.
    time.sleep(1.0)
    if victim[0] in processes():
        fail("render %d outlived its killed worker %d" % victim)
    if running.wait(timeout=600) != 0:
        log.seek(0)
        fail("the sweep with a killed worker failed", log.read())
    if results(os.path.join(killed, "results.csv")) != results(os.path.join(serial, "results.csv")):
        fail("results.csv differs from the single-worker run's")
    print("check_dask: worker %d killed during render %d; the task ran again and results.csv is the "
          "single-worker run's" % (victim[1], victim[0]))

    # 2. A task that fails for a reason of its own.
    scene = os.path.join(args.work, "big_stl.json")
    slab = {"name": "big_stl", "shape": {"type": "slab", "size": 40, "thickness": 4, "resolution": 48},
            "material": "skin1", "lights": [{"type": "directional", "direction": [0, 0, 1], "intensity": [1, 1, 1]}],
            "camera": {"eye": [0, 0, 80], "target": [0, 0, 0], "up": [0, 1, 0], "fov_y": 36, "width": 64, "height": 64},
            "algorithm": {"stl_capacity": 4096}}
    json.dump(slab, open(scene, "w"))
    failing = os.path.join(args.work, "failing")
    done = subprocess.run(sweep(args.sss, failing, "--scene", scene, "--jobs", "2", "--only",
                                "mode-fixed_profile-default|table_mapping-r_table_size-64$"), capture_output=True, text=True)
    if done.returncode != 1:
        fail("a sweep with a failing task exited %d, expected 1" % done.returncode, done.stdout + done.stderr)
    rows = {r["mode"]: r for r in csv.DictReader(open(os.path.join(failing, "results.csv")))}
    if "profile 'default' has 2048" not in rows["fixed"]["failed"] or rows["float"]["failed"] or not rows["float"]["sss_rel_rmse"]:
        fail("results.csv does not record the failure and the other result: %s" % rows)
    if done.stdout.count("FAILED") != 1:
        fail("the failing task was not attempted exactly once", done.stdout)
    print("check_dask: the failing task is recorded once with its message, the other finished, exit 1")

    # 3. An unreachable scheduler.
    done = subprocess.run(sweep(args.sss, os.path.join(args.work, "nowhere"), "--scheduler", "tcp://127.0.0.1:9"),
                          capture_output=True, text=True, timeout=120)
    if done.returncode != 2 or "tcp://127.0.0.1:9" not in done.stderr:
        fail("an unreachable scheduler: exit %d" % done.returncode, done.stderr)
    print("check_dask: an unreachable scheduler is refused")

    # 4. A scheduler and a worker started as README says, on loopback.
    root = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
    node = os.path.join(root, "scripts", "dask_node.sh")
    port = rng.randrange(20000, 40000)
    address = "tcp://127.0.0.1:%d" % port
    nodes = [subprocess.Popen(["bash", node, "scheduler", "--port", str(port), "--dashboard-address", ":0"],
                              stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)]
    time.sleep(3)
    nodes.append(subprocess.Popen(["bash", node, "worker", address, "--nworkers", "2"], stdout=subprocess.DEVNULL,
                                  stderr=subprocess.DEVNULL))
    try:
        remote = os.path.join(args.work, "remote")
        done = subprocess.run(sweep(args.sss, remote, "--only", ONLY, "--scheduler", address), capture_output=True,
                              text=True, timeout=600)
        if done.returncode != 0:
            fail("the sweep on the hand-started cluster failed", done.stdout + done.stderr)
        if results(os.path.join(remote, "results.csv")) != results(os.path.join(serial, "results.csv")):
            fail("results.csv on the hand-started cluster differs from the local run's")
    finally:
        for process in nodes:
            process.terminate()
            process.wait(timeout=60)
    print("check_dask: all checks passed")


if __name__ == "__main__":
    main()
