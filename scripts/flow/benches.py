"""Verilator co-simulation benches: one unit against its vector set (testbench/cosim/stream_tb.cpp)
and the whole pipeline, or its AXI4-Stream wrapper, against a frame's vector set
(testbench/cosim/top_tb.cpp), bit for bit with the C-simulation, at full rate and under random
valid gaps and a reset (the top also under backpressure on its output; a unit cannot stall).

Waveforms: a bench built with --trace-fst (-DTB_TRACE) writes an FST file of a window of cycles.
The normal benches are built without tracing, so a mismatch-free run pays nothing for it; when a
run has a mismatch, the traced bench is built and the same run (same seed, so the same cycles)
is repeated with a window around the first mismatch. `trace=True` traces every run whole."""
import json
import os
import shutil
import subprocess
import time

from . import tool_cache, vectors


SOURCE_DIR = os.path.abspath(os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", ".."))
TESTBENCH = os.path.join(SOURCE_DIR, "testbench", "cosim", "stream_tb.cpp")
TOP_TESTBENCH = os.path.join(SOURCE_DIR, "testbench", "cosim", "top_tb.cpp")
# The cycles of the automatic waveform before and after the first mismatch: the mismatching
# item's way through the unit, or the last ASL entries a pixel's sum took in the top.
WINDOW_BEFORE, WINDOW_AFTER = 2000, 50
WHOLE_RUN = (0, 1 << 62)
RUNS = ("full_rate", "random_gaps_reset")  # a unit's; the top's has backpressure on l_sss_out too
# Runs at full rate with every register and memory starting from random bits (Verilator
# --x-initial unique --x-assign unique, one seed each): the outputs after reset must still be the
# C-simulation's, bit for bit.
X_SEEDS = (1, 2, 3)
X_BUILD_FLAGS = ("--x-assign", "unique", "--x-initial", "unique")


def x_seed_runs(full_rate_arguments, seeds=X_SEEDS):
    return {"x_initial_seed_%d" % seed: full_rate_arguments + ["--x-seed", str(seed)] for seed in seeds}


def verilate(top_module, sources, work, binary, cflags, trace, jobs, extra=()):
    """Builds a Verilator bench in work/obj (work/obj_trace with --trace-fst); returns the binary.
    The build is incremental, but only over a build that finished: make trusts any object file
    that is newer than its source, also one a killed compiler left half-written, so a folder
    without the marker of a finished build is emptied first."""
    obj = os.path.join(work, "obj_trace" if trace else "obj")
    flags = (["-O3", "-Wall", "-Wno-UNUSEDSIGNAL"] + list(X_BUILD_FLAGS) + ["--top-module", top_module, "-o", binary,
             "-CFLAGS", cflags + (" -DTB_TRACE" if trace else "")] + (["--trace-fst"] if trace else []) + list(extra)
             + [os.path.abspath(p) for p in sources])

    def build():
        finished = os.path.join(obj, "build_finished")
        if not os.path.exists(finished):
            shutil.rmtree(obj, ignore_errors=True)
        else:
            os.remove(finished)
        command = ["verilator", "--cc", "--exe", "--build", "-j", str(jobs), "--Mdir", obj] + flags
        run = subprocess.run(command, capture_output=True, text=True)
        if run.returncode != 0:
            raise RuntimeError("verilator build of %s failed: %s" % (top_module, (run.stderr or run.stdout)[-2000:]))
        open(finished, "w").close()

    # The bench's binary depends on the sources (and the project headers they include, from the
    # source tree's root: the benches' -I), the flags and the two compilers only (verilated.mk calls g++).
    tool_cache.run("verilator_bench", [("verilator", "--version"), ("g++", "--version")], flags, sources,
                   [os.path.join(obj, binary)], build, include_dirs=[SOURCE_DIR])
    return os.path.join(obj, binary)


def run_bench(command, what):
    run = subprocess.run(command, capture_output=True, text=True)
    try:
        result = json.loads(run.stdout.strip().splitlines()[-1])
    except (IndexError, ValueError):
        # A $fatal or a failed check of the RTL is printed by Verilator on stdout.
        raise RuntimeError("%s printed no result (exit status %d): %s" % (what, run.returncode, (run.stderr + run.stdout)[-1000:]))
    result["messages"] = run.stderr.strip().splitlines()[:10]
    return result


def fst_arguments(path, window):
    return ["--fst", path, str(window[0]), str(window[1])]


def mismatch_window(result):
    cycle = result["first_mismatch"]["cycle"]
    return max(0, cycle - WINDOW_BEFORE), cycle + WINDOW_AFTER


def in_flow_dir(path, work):
    """`path` relative to the flow's DIR (benches work in DIR/cosim/<name>), as the report names files."""
    return os.path.relpath(path, os.path.dirname(os.path.dirname(os.path.abspath(work))))


def waveforms_for(runs, work, prefix, command_of):
    """Repeats every run that had a mismatch with the traced bench and a window around its first
    mismatch; records the FST file in the run."""
    for label, run in runs.items():
        if not run["mismatches"] or not run.get("first_mismatch"):
            continue
        window = mismatch_window(run)
        path = os.path.join(work, "%s_%s_mismatch.fst" % (prefix, label))
        run_bench(command_of(label) + fst_arguments(path, window), "traced re-run of %s %s" % (prefix, label))
        run["mismatch_waveform"] = {"fst": in_flow_dir(path, work), "first_cycle": window[0], "last_cycle": window[1],
                                    "mismatch_fst_time": run["first_mismatch"]["fst_time"]}
        print("cosim: %s %s: first mismatch at cycle %d; waveform of cycles %d-%d in %s"
              % (prefix, label, run["first_mismatch"]["cycle"], window[0], window[1], path), flush=True)


def cosimulate(verilog_path, name, vectors_dir, work, trace=False):
    """Builds the Verilator bench for one unit and replays its vector set: at full rate (for
    throughput and latency), with random valid gaps (no backpressure: a unit cannot stall,
    xls_units.codegen_options) and a reset in the middle of the stream, and at full rate from
    random initial register values (X_SEEDS). Every output is compared bit for bit with the C-simulation's, and the
    first mismatch of a run is reported field by field, with a waveform around it. With `trace`,
    both runs are dumped whole (work/<name>_<run>.fst)."""
    os.makedirs(work, exist_ok=True)
    started = time.time()
    flags = "-O2 -I%s -DTB_TOP=V%s -DTB_HDR='\"V%s.h\"' -DTB_IN=%s_in -DTB_OUT=%s_out" % (SOURCE_DIR, name, name, name, name)
    # One job: the units' benches are built in parallel.
    build = lambda traced: verilate(name, [verilog_path, TESTBENCH], work, "tb", flags, traced, 1)
    binary = build(trace)
    build_s = time.time() - started
    n = vectors.read(vectors_dir).manifest["streams"]["in"]["records"]
    arguments = {"full_rate": ["1", "1", "1", "-1"], "random_gaps_reset": ["0.7", "1", "2", str(n)]}
    runs = {}
    for label in RUNS:
        command = [binary, vectors_dir] + arguments[label]
        if trace:
            path = os.path.join(work, "%s_%s.fst" % (name, label))
            runs[label] = dict(run_bench(command + fst_arguments(path, WHOLE_RUN), "cosim of %s (%s)" % (name, label)),
                               waveform=in_flow_dir(path, work))
        else:
            runs[label] = run_bench(command, "cosim of %s (%s)" % (name, label))
    arguments.update(x_seed_runs(arguments["full_rate"]))
    for label in x_seed_runs(arguments["full_rate"]):
        runs[label] = run_bench([binary, vectors_dir] + arguments[label], "cosim of %s (%s)" % (name, label))
    if any(r["mismatches"] for r in runs.values()):
        traced = binary if trace else build(True)
        waveforms_for(runs, work, name, lambda label: [traced, vectors_dir] + arguments[label])
    result = dict(runs["full_rate"])
    result["mismatches"] = sum(r["mismatches"] for r in runs.values())
    result["first_mismatch"] = next((r["first_mismatch"] for r in runs.values() if r["mismatches"]), None)
    result["runs"] = runs
    result["x_initial_seeds"] = list(X_SEEDS)
    result["build_s"] = round(build_s, 2)
    return result


def build_top_bench(verilog_paths, work, parameters, trace=False, axi_stream=False):
    """The Verilator model of sss_top (at `parameters`, e.g. {"LANES": 4}), or of its AXI4-Stream
    wrapper sss_top_axis (then the wrapper's file is among `verilog_paths`), and its units, with
    top_tb.cpp; returns the binary."""
    overrides = ["-G%s=%d" % kv for kv in sorted(parameters.items())]
    top_module = "sss_top_axis" if axi_stream else "sss_top"
    return verilate(top_module, list(verilog_paths) + [TOP_TESTBENCH], work, "top_tb",
                    "-O1 -I%s%s" % (SOURCE_DIR, " -DTB_AXI_STREAM" if axi_stream else ""), trace, 2, overrides)


def top_cosimulation(work, frame_dir, frame, verilog_paths, parameters, rtl_output=None, trace=False, axi_stream=False):
    """The whole pipeline on the frame `render --mode fixed` dumped (a vector set): at full rate
    (cycles), then with random valid gaps, backpressure and a reset in the middle of pass 2.
    With `rtl_output`, only the full-rate run, its L_sss written there as a vector set. With
    `axi_stream`, the same through the AXI4-Stream wrapper (tlast checked too). A run with a
    mismatch gets a waveform around its first one; `trace` dumps every run whole."""
    os.makedirs(work, exist_ok=True)
    frame_set = vectors.read(frame_dir)
    notes = frame_set.notes
    stl_count = frame_set.manifest["streams"]["sampler_in"]["records"]
    prefix = "sss_top_axis" if axi_stream else "sss_top"
    started = time.time()
    binary = build_top_bench(verilog_paths, work, parameters, trace, axi_stream)
    build_s = time.time() - started
    arguments = {"full_rate": ["1", "1", "1", "-1", rtl_output or "-"]}

    def run(label, bench=binary):
        command = [bench, frame_dir] + arguments[label]
        if not trace:
            return run_bench(command, "top co-simulation (%s)" % label)
        path = os.path.join(work, "%s_%s.fst" % (prefix, label))
        return dict(run_bench(command + fst_arguments(path, WHOLE_RUN), "top co-simulation (%s)" % label),
                    waveform=in_flow_dir(path, work))

    full = run("full_rate")
    if full["asl_overflow"] != notes["asl_overflow"]:  # survivors beyond the capacity, as counted by the C-simulation
        full["mismatches"] += 1
        full["messages"].append("ASL overflow %d, the C-simulation's %d" % (full["asl_overflow"], notes["asl_overflow"]))
    runs = {"full_rate": full}
    if rtl_output is None:
        reset_at = stl_count + (full["cycles"] - stl_count) // 2
        arguments["random_gaps_backpressure_reset"] = ["0.7", "0.6", "2", str(reset_at), "-"]
        runs["random_gaps_backpressure_reset"] = dict(run("random_gaps_backpressure_reset"), reset_cycle=reset_at)
        arguments.update(x_seed_runs(arguments["full_rate"], X_SEEDS[:2]))
        runs.update({label: run_bench([binary, frame_dir] + arguments[label], "top co-simulation (%s)" % label)
                     for label in x_seed_runs(arguments["full_rate"], X_SEEDS[:2])})
    if any(r["mismatches"] for r in runs.values()):
        traced = binary if trace else build_top_bench(verilog_paths, work, parameters, True, axi_stream)
        waveforms_for(runs, work, prefix, lambda label: [traced, frame_dir] + arguments[label])
    result = dict(full, build_s=round(build_s, 2), frame=frame, runs=runs)
    result["mismatches"] = sum(r["mismatches"] for r in runs.values())
    result["first_mismatch"] = next((r["first_mismatch"] for r in runs.values() if r["mismatches"]), None)
    return result
