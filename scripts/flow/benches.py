"""Verilator co-simulation benches: one unit against its vector set (testbench/cosim/stream_tb.cpp)
and the whole pipeline against a frame's vector set (testbench/cosim/top_tb.cpp), bit for bit
with the C-simulation, at full rate and under random valid gaps, backpressure and a reset."""
import json
import os
import subprocess
import time

from . import vectors


SOURCE_DIR = os.path.abspath(os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", ".."))
TESTBENCH = os.path.join(SOURCE_DIR, "testbench", "cosim", "stream_tb.cpp")
TOP_TESTBENCH = os.path.join(SOURCE_DIR, "testbench", "cosim", "top_tb.cpp")


def cosimulate(verilog_path, name, vectors_dir, work):
    """Builds the Verilator bench for one unit and replays its vector set twice: at full rate (for
    throughput and latency), then with random valid gaps, random backpressure and a reset in the
    middle of the stream. Every output is compared bit for bit with the C-simulation's."""
    os.makedirs(work, exist_ok=True)
    started = time.time()
    flags = "-O2 -I%s -DTB_TOP=V%s -DTB_HDR='\"V%s.h\"' -DTB_IN=%s_in -DTB_OUT=%s_out" % (SOURCE_DIR, name, name, name, name)
    build = subprocess.run(["verilator", "--cc", "--exe", "--build", "-j", "1", "-O3", "-Wall", "-Wno-UNUSEDSIGNAL",
                            "--top-module", name, "--Mdir", os.path.join(work, "obj"), "-o", "tb", "-CFLAGS", flags,
                            os.path.abspath(verilog_path), os.path.abspath(TESTBENCH)], capture_output=True, text=True)
    if build.returncode != 0:
        raise RuntimeError("verilator build of %s failed: %s" % (name, (build.stderr or build.stdout)[-2000:]))
    build_s = time.time() - started
    binary = os.path.join(work, "obj", "tb")
    runs = {}
    n = vectors.read(vectors_dir).manifest["streams"]["in"]["records"]
    for label, args in (("full_rate", ["1", "1", "1", "-1"]), ("random_gaps_backpressure_reset", ["0.7", "0.6", "2", str(n)])):
        run = subprocess.run([binary, vectors_dir] + args, capture_output=True, text=True)
        try:
            runs[label] = json.loads(run.stdout.strip().splitlines()[-1])
        except (IndexError, ValueError):
            raise RuntimeError("cosim of %s (%s) printed no result: %s" % (name, label, run.stderr[-500:]))
    result = dict(runs["full_rate"])
    result["mismatches"] = sum(r["mismatches"] for r in runs.values())
    result["runs"] = runs
    result["build_s"] = round(build_s, 2)
    return result




def build_top_bench(verilog_paths, work, parameters):
    """The Verilator model of sss_top (at `parameters`, e.g. {"LANES": 4}) and its units, with
    top_tb.cpp; returns the binary."""
    os.makedirs(work, exist_ok=True)
    overrides = ["-G%s=%d" % kv for kv in sorted(parameters.items())]
    build = subprocess.run(["verilator", "--cc", "--exe", "--build", "-j", "2", "-O3", "-Wall", "-Wno-UNUSEDSIGNAL",
                            "--top-module", "sss_top", "--Mdir", os.path.join(work, "obj"), "-o", "top_tb",
                            "-CFLAGS", "-O1 -I%s" % SOURCE_DIR] + overrides + [os.path.abspath(p) for p in verilog_paths]
                           + [os.path.abspath(TOP_TESTBENCH)], capture_output=True, text=True)
    if build.returncode != 0:
        raise RuntimeError("verilator build of sss_top failed: %s" % (build.stderr or build.stdout)[-2000:])
    return os.path.join(work, "obj", "top_tb")


def run_top_bench(binary, frame_dir, p_valid, p_ready, seed, reset_cycle, output="-"):
    run = subprocess.run([binary, frame_dir, str(p_valid), str(p_ready), str(seed), str(reset_cycle), output],
                         capture_output=True, text=True)
    try:
        result = json.loads(run.stdout.strip().splitlines()[-1])
    except (IndexError, ValueError):
        raise RuntimeError("top co-simulation printed no result: %s" % run.stderr[-1000:])
    result["messages"] = run.stderr.strip().splitlines()[:10]
    return result


def top_cosimulation(work, frame_dir, frame, verilog_paths, parameters, rtl_output=None):
    """The whole pipeline on the frame `render --mode fixed` dumped (a vector set): at full rate
    (cycles), then with random valid gaps, backpressure and a reset in the middle of pass 2.
    With `rtl_output`, only the full-rate run, its L_sss written there as a vector set."""
    os.makedirs(work, exist_ok=True)
    notes = vectors.read(frame_dir).notes
    stl_count = vectors.read(frame_dir).manifest["streams"]["sampler_in"]["records"]
    started = time.time()
    binary = build_top_bench(verilog_paths, work, parameters)
    build_s = time.time() - started
    full = run_top_bench(binary, frame_dir, 1, 1, 1, -1, rtl_output or "-")
    if full["asl_overflow"] != notes["asl_overflow"]:  # survivors beyond the capacity, as counted by the C-simulation
        full["mismatches"] += 1
        full["messages"].append("ASL overflow %d, the C-simulation's %d" % (full["asl_overflow"], notes["asl_overflow"]))
    result = dict(full, build_s=round(build_s, 2), frame=frame, runs={"full_rate": full})
    if rtl_output is None:
        reset_at = stl_count + (full["cycles"] - stl_count) // 2
        disturbed = run_top_bench(binary, frame_dir, 0.7, 0.6, 2, reset_at)
        result["runs"]["random_gaps_backpressure_reset"] = dict(disturbed, reset_cycle=reset_at)
        result["mismatches"] = full["mismatches"] + disturbed["mismatches"]
    return result
