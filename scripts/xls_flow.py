#!/usr/bin/env python3
"""The open HLS flow after the front end (`sss hls` writes DIR/flow.json, DIR/ir, DIR/vectors):

1. parse each kernel's XLS IR and check it against the C-simulation's vectors with the XLS JIT
   (bit for bit: the front end's lowering is proven before anything is synthesised);
2. optimise, schedule against the delay model at the clock target and emit pipelined Verilog;
3. lint with Verilator -Wall; 4. synthesise with Yosys synth_xilinx (7-series) for resources and
   co-simulate with Verilator against the C-simulation's vectors (testbench/cosim/stream_tb.cpp);
5. write DIR/hls_report.json, DIR/hls_report.md and DIR/cosim_report.json.

Usage: xls_flow.py DIR
"""
import concurrent.futures
import json
import os
import re
import shutil
import subprocess
import sys
import time

import xls


def first_line(error):
    """XLS exceptions carry stack addresses after the first line."""
    return str(error).splitlines()[0] if str(error) else repr(error)


def check_ir(ir_text, name, vectors):
    """Runs the IR function on every vector with the JIT; returns (vectors, mismatches, first)."""
    package = xls.parse_ir_package(ir_text)
    function = package.get_function(name)
    jit = function.to_jit()
    inputs, outputs = vectors["inputs"], vectors["outputs"]
    mismatches, first = 0, None
    for row in vectors["vectors"]:
        args = [xls.Value.make_ubits(p["width"], row[i]) for i, p in enumerate(inputs)]
        result = jit.run(args)
        for k, port in enumerate(outputs):
            got = result.get_element(k).get_bits().to_uint64()
            want = row[len(inputs) + k]
            if got != want:
                mismatches += 1
                if first is None:
                    first = {"output": port["name"], "inputs": row[: len(inputs)], "got": got, "want": want}
    return len(vectors["vectors"]), mismatches, first


def rom_to_block_ram(verilog):
    """XLS emits a literal array as `wire [W:0] r[N]; assign r[i] = V;`, which synthesis always
    maps to LUTs. As a `reg` array with constant initial contents, Yosys infers a block RAM
    wherever a register sits on its address or data (the Yosys rule for ROM inference)."""
    declarations = re.findall(r"^\s*wire (\[[^\]]+\]) (\w+)\s*\[([^\]]+)\];\s*$", verilog, re.M)
    for width, name, depth in declarations:
        assigns = re.findall(r"^\s*assign %s\[(\d+)\] = ([^;]+);\s*$" % re.escape(name), verilog, re.M)
        if not assigns:
            continue
        verilog = re.sub(r"^\s*assign %s\[\d+\] = [^;]+;\s*\n" % re.escape(name), "", verilog, flags=re.M)
        body = "\n".join("    %s[%s] = %s;" % (name, i, v) for i, v in assigns)
        verilog = re.sub(r"^(\s*)wire %s %s\s*\[%s\];" % (re.escape(width), name, re.escape(depth)),
                         r"\1reg %s %s [%s];\n\1initial begin\n%s\n\1end" % (width, name, depth, body.replace("\\", "\\\\")),
                         verilog, count=1, flags=re.M)
    return verilog


def stages_of(verilog):
    """The API returns only the Verilog; a proc pipeline names its stage registers pN_inputs_valid,
    so the stage count is 1 + the largest N (the measured latency comes from co-simulation)."""
    stages = [int(n) for n in re.findall(r"reg p(\d+)_inputs_valid", verilog)]
    return 1 + max(stages, default=0)


def yosys_resources(verilog_path, top, log_path):
    script = "read_verilog %s; synth_xilinx -family xc7 -top %s; stat" % (verilog_path, top)
    started = time.time()
    run = subprocess.run(["yosys", "-q", "-l", log_path, "-p", script], capture_output=True, text=True)
    if run.returncode != 0:
        raise RuntimeError("yosys failed on %s: %s" % (verilog_path, (run.stderr or run.stdout).strip().splitlines()[-1:]))
    log = open(log_path).read()
    stat = log[log.rfind("Number of cells"):]
    cells = {m.group(2): int(m.group(1)) for m in re.finditer(r"^\s+(\d+)\s+(\S+)\s*$", stat, re.M)}
    if not cells:  # yosys 0.23 prints "  <name>   <count>"
        cells = {m.group(1): int(m.group(2)) for m in re.finditer(r"^\s+(\w+)\s+(\d+)\s*$", stat, re.M)}
    lut = sum(v for k, v in cells.items() if re.fullmatch(r"LUT\d", k))
    ff = sum(v for k, v in cells.items() if re.fullmatch(r"FD[RSCP]E", k))
    dsp = cells.get("DSP48E1", 0)
    bram18 = cells.get("RAMB18E1", 0) + 2 * cells.get("RAMB36E1", 0)
    return {"lut": lut, "ff": ff, "dsp": dsp, "bram": bram18, "bram_unit": "RAMB18E1 equivalents",
            "muxf7": cells.get("MUXF7", 0), "muxf8": cells.get("MUXF8", 0), "carry4": cells.get("CARRY4", 0),
            "seconds": round(time.time() - started, 2)}


def lint(verilog_path, top):
    # -Wno-UNUSEDSIGNAL: XLS leaves the unused bits of bit slices and the unused reset of pure
    # function pipelines as signals; everything else of -Wall is enforced.
    run = subprocess.run(["verilator", "--lint-only", "-Wall", "-Wno-UNUSEDSIGNAL", "--top-module", top, verilog_path],
                         capture_output=True, text=True)
    warnings = [l for l in (run.stderr + run.stdout).splitlines() if l.startswith("%Warning") or l.startswith("%Error")]
    return {"clean": run.returncode == 0 and not warnings, "messages": warnings[:20]}


TESTBENCH = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "testbench", "cosim", "stream_tb.cpp")


def cosimulate(verilog_path, name, vectors, work):
    """Builds the Verilator bench for one kernel and replays the vectors twice: at full rate (for
    throughput and latency), then with random valid gaps, random backpressure and a reset in the
    middle of the stream. Every output is compared bit for bit with the C-simulation's."""
    os.makedirs(work, exist_ok=True)
    table = os.path.join(work, "vectors.txt")
    with open(table, "w") as f:
        f.write("inputs " + " ".join(str(p["width"]) for p in vectors["inputs"]) + "\n")
        f.write("outputs " + " ".join(str(p["width"]) for p in vectors["outputs"]) + "\n")
        for row in vectors["vectors"]:
            f.write(" ".join("%x" % w for w in row) + "\n")
    started = time.time()
    flags = "-O2 -DTB_TOP=V%s -DTB_HDR='\"V%s.h\"' -DTB_IN=%s_in -DTB_OUT=%s_out" % (name, name, name, name)
    build = subprocess.run(["verilator", "--cc", "--exe", "--build", "-j", "1", "-O3", "-Wall", "-Wno-UNUSEDSIGNAL",
                            "--top-module", name, "--Mdir", os.path.join(work, "obj"), "-o", "tb", "-CFLAGS", flags,
                            os.path.abspath(verilog_path), os.path.abspath(TESTBENCH)], capture_output=True, text=True)
    if build.returncode != 0:
        raise RuntimeError("verilator build of %s failed: %s" % (name, (build.stderr or build.stdout)[-2000:]))
    build_s = time.time() - started
    binary = os.path.join(work, "obj", "tb")
    runs = {}
    n = len(vectors["vectors"])
    for label, args in (("full_rate", ["1", "1", "1", "-1"]), ("random_gaps_backpressure_reset", ["0.7", "0.6", "2", str(n)])):
        run = subprocess.run([binary, table] + args, capture_output=True, text=True)
        try:
            runs[label] = json.loads(run.stdout.strip().splitlines()[-1])
        except (IndexError, ValueError):
            raise RuntimeError("cosim of %s (%s) printed no result: %s" % (name, label, run.stderr[-500:]))
    result = dict(runs["full_rate"])
    result["mismatches"] = sum(r["mismatches"] for r in runs.values())
    result["runs"] = runs
    result["build_s"] = round(build_s, 2)
    return result


def codegen(ir_opt, name, clock_ps, delay_model):
    package = xls.parse_ir_package(ir_opt)
    # Ready/valid streaming ports <channel>, <channel>_vld, <channel>_rdy; a synchronous reset;
    # registered inputs and outputs for FPGA timing; one item per cycle or a scheduling error.
    options = dict(generator="pipeline", delay_model=delay_model, clock_period_ps=clock_ps, module_name=name,
                   flop_inputs=True, flop_outputs=True, reset="rst", streaming_channel_valid_suffix="_vld",
                   streaming_channel_ready_suffix="_rdy", worst_case_throughput=1)
    try:
        return package.schedule_and_codegen(**options).get_verilog_text()
    except Exception as error:  # the clock cannot be met: report the feasible period
        try:
            xls.parse_ir_package(ir_opt).schedule_and_codegen(**dict(options, minimize_clock_on_failure=True))
        except Exception as detail:
            raise RuntimeError("%s: scheduling at %d ps failed: %s" % (name, clock_ps, first_line(detail)))
        raise RuntimeError("%s: scheduling at %d ps failed: %s" % (name, clock_ps, first_line(error)))


def main():
    if len(sys.argv) != 2:
        sys.exit(__doc__)
    out = sys.argv[1]
    flow = json.load(open(os.path.join(out, "flow.json")))
    os.makedirs(os.path.join(out, "verilog"), exist_ok=True)
    os.makedirs(os.path.join(out, "yosys"), exist_ok=True)
    clock_ps, delay_model = flow["clock_ps"], flow["delay_model"]
    report = {"scene": flow["scene"], "profile": flow["profile"], "clock_ps": clock_ps, "delay_model": delay_model,
              "lanes": flow["lanes"], "kernels": {}, "timings_s": {}}
    started = time.time()
    verilog_paths = {}
    for kernel in flow["kernels"]:
        name = kernel["name"]
        t0 = time.time()
        ir = open(os.path.join(out, "ir", name + ".ir")).read()
        vectors = json.load(open(os.path.join(out, "vectors", name + ".json")))
        try:
            count, mismatches, first = check_ir(ir, name, vectors)
        except Exception as error:
            sys.exit("xls_flow: %s: the IR does not parse or run: %s" % (name, first_line(error)))
        ir_opt = xls.optimize_ir(ir, name + "_stream")
        open(os.path.join(out, "ir", name + ".opt.ir"), "w").write(ir_opt)
        verilog = rom_to_block_ram(codegen(ir_opt, name, clock_ps, delay_model))
        path = os.path.join(out, "verilog", name + ".v")
        open(path, "w").write(verilog)
        verilog_paths[name] = path
        stages = stages_of(verilog)
        report["kernels"][name] = {
            "description": kernel["description"], "trace_nodes": kernel["trace_nodes"],
            "ir_check": {"vectors": count, "mismatches": mismatches, "first_mismatch": first},
            "stages": stages, "ii": 1, "clock_ps": clock_ps,
            "critical_path_ps": None,
            "critical_path_note": "this XLS release's Python API returns only the Verilog text, no schedule",
            "verilog": os.path.relpath(path, out), "lint": lint(path, name)}
        report["timings_s"][name + "_ir_check_and_codegen"] = round(time.time() - t0, 2)
        print("xls_flow: %-18s %5d vectors, %d mismatches, %d stages" % (name, count, mismatches, stages), flush=True)
    t0 = time.time()
    cosim = {"kernels": {}}
    with concurrent.futures.ThreadPoolExecutor(max_workers=os.cpu_count() or 2) as pool:
        synthesis = {name: pool.submit(yosys_resources, path, name, os.path.join(out, "yosys", name + ".log"))
                     for name, path in verilog_paths.items()}
        benches = {name: pool.submit(cosimulate, path, name, json.load(open(os.path.join(out, "vectors", name + ".json"))),
                                     os.path.join(out, "cosim", name))
                   for name, path in verilog_paths.items()}
        for name in verilog_paths:
            kernel = report["kernels"][name]
            kernel["resources_xc7"] = synthesis[name].result()
            kernel["yosys_log"] = os.path.join("yosys", name + ".log")
            result = benches[name].result()
            cosim["kernels"][name] = result
            kernel["latency_cycles"] = result["latency_cycles"]
            kernel["ii"] = round(1.0 / result["items_per_cycle"]) if result["items_per_cycle"] else None
            print("xls_flow: %-18s co-simulation %d vectors, %d mismatches, latency %d cycles, %.3f items/cycle"
                  % (name, result["vectors"], result["mismatches"], result["latency_cycles"], result["items_per_cycle"]),
                  flush=True)
    report["timings_s"]["yosys_and_cosim"] = round(time.time() - t0, 2)
    json.dump(cosim, open(os.path.join(out, "cosim_report.json"), "w"), indent=2)
    report["timings_s"]["total"] = round(time.time() - started, 2)
    json.dump(report, open(os.path.join(out, "hls_report.json"), "w"), indent=2)
    write_markdown(report, os.path.join(out, "hls_report.md"))
    failed = [n for n, k in report["kernels"].items()
              if k["ir_check"]["mismatches"] or not k["lint"]["clean"] or cosim["kernels"][n]["mismatches"]]
    print("xls_flow: wrote %s/hls_report.json and hls_report.md (%.1f s)" % (out, report["timings_s"]["total"]))
    if failed:
        sys.exit("xls_flow: IR or co-simulation mismatches, or lint warnings, in: " + ", ".join(failed))


def write_markdown(report, path):
    lines = ["# HLS report", "",
             "Scene `%s`, profile `%s`, clock target %d ps (%s delay model), Yosys synth_xilinx (7-series)."
             % (report["scene"], report["profile"], report["clock_ps"], report["delay_model"]), "",
             "| kernel | stages | latency (cycles) | II | IR check (vectors / mismatches) | lint | LUT | FF | DSP | BRAM18 |",
             "|---|---|---|---|---|---|---|---|---|---|"]
    for name, k in report["kernels"].items():
        r = k["resources_xc7"]
        lines.append("| %s | %d | %s | %d | %d / %d | %s | %d | %d | %d | %d |" % (
            name, k["stages"], k.get("latency_cycles", "-"), k["ii"], k["ir_check"]["vectors"], k["ir_check"]["mismatches"],
            "clean" if k["lint"]["clean"] else "warnings", r["lut"], r["ff"], r["dsp"], r["bram"]))
    lines += ["", "Timings (s): " + ", ".join("%s %.1f" % kv for kv in report["timings_s"].items()), ""]
    open(path, "w").write("\n".join(lines))


if __name__ == "__main__":
    main()
