"""Tasks on Dask distributed (PyPI dask and distributed): the sweep's renders and designs.

By default the tasks run on a LocalCluster of worker processes on this machine; with a scheduler
address, on the workers of a running `dask scheduler` (README "Sweeps on several machines").
Every worker must see the same paths - the repository, the sss executable, the output folder -
through a shared file system: a task's result is a folder there, vouched for by its SHA256SUMS
(flow/files.py), and what a task returns is read from it. So a worker lost in the middle of a
task loses only that task, which the scheduler gives to another worker (up to Dask's
allowed-failures, 3 by default, then the task is failed with KilledWorker); a task that fails for
a reason of its own is failed at once, never retried.
"""
import ctypes
import logging
import os
import signal
import subprocess
import sys
import time

import distributed

_PR_SET_PDEATHSIG = 1  # linux/prctl.h


def _die_with_parent():
    ctypes.CDLL("libc.so.6", use_errno=True).prctl(_PR_SET_PDEATHSIG, signal.SIGKILL)


def run_command(command):
    """subprocess.run with the output captured, and the child killed when the worker that started
    it dies (PR_SET_PDEATHSIG), so that a lost worker leaves no process writing into the results."""
    return subprocess.run(command, capture_output=True, text=True, preexec_fn=_die_with_parent)


def connect(scheduler, workers, label):
    """A client of the scheduler at `scheduler`, or of a new LocalCluster of `workers` processes of
    one thread each. Prints the dashboard's address. Exits 2 when the scheduler cannot be reached."""
    # The workers unpickle tasks that import the flow package: scripts/ on their path.
    scripts = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
    os.environ["PYTHONPATH"] = os.pathsep.join(p for p in (scripts, os.environ.get("PYTHONPATH")) if p)
    if scheduler:
        try:
            client = distributed.Client(scheduler, timeout="10s")
        except (OSError, TimeoutError) as error:
            print("%s: --scheduler %s: cannot connect (%s)" % (label, scheduler, error), file=sys.stderr)
            sys.exit(2)
    else:
        cluster = distributed.LocalCluster(n_workers=workers, threads_per_worker=1, processes=True,
                                           dashboard_address="127.0.0.1:0", silence_logs=logging.ERROR)
        client = distributed.Client(cluster)
    print("%s: Dask dashboard at %s (%d workers)" % (label, client.dashboard_link,
                                                     len(client.scheduler_info()["workers"])), flush=True)
    return client


def close(client):
    cluster = client.cluster
    client.close()
    if cluster is not None:
        cluster.close()


def _duration(seconds):
    seconds = int(round(seconds))
    return "%dh%02dm" % (seconds // 3600, seconds // 60 % 60) if seconds >= 3600 else "%dm%02ds" % (seconds // 60, seconds % 60)


def run_tasks(client, tasks, label, describe=lambda result: ""):
    """Runs `tasks`, a list of (key, function, args), one Dask task each under its key (a key
    submitted twice runs once). Yields (key, result, error) as each finishes - error is None or
    the task's message - after a progress line: done/total, running, failed, ETA, the key and
    describe(result)."""
    futures = {client.submit(function, *args, key=key, pure=False, retries=0): key for key, function, args in tasks}
    start, done, failed = time.time(), 0, 0
    for future in distributed.as_completed(futures):
        key = futures[future]
        result, error = None, None
        if future.status == "error":
            exception = future.exception()
            error = "%s: %s" % (type(exception).__name__, exception)
            failed += 1
        else:
            result = future.result()
        done += 1
        # A worker holds more tasks than it has threads; as many as its threads run.
        threads = client.nthreads()
        running = sum(min(len(keys), threads.get(worker, 1)) for worker, keys in client.processing().items())
        eta = (time.time() - start) / done * (len(futures) - done)
        print("%s: [%d/%d] running %d, failed %d, ETA %s: %s%s" % (label, done, len(futures), running, failed, _duration(eta),
                                                                 key, " FAILED " + error if error else describe(result)),
              flush=True)
        yield key, result, error
