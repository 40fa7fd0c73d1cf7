#!/usr/bin/env python3
"""The open HLS flow after the front end (`sss hls` writes DIR/pipeline.json, the schema of
docs/pipeline_schema.md, DIR/flow.json, the run's settings, DIR/ir and the vector sets DIR/vectors):

1. parse each kernel's XLS IR and check it against the C-simulation's vectors with the XLS JIT
   (bit for bit: the front end's lowering is proven before anything is synthesised);
2. optimise, schedule against the delay model at the clock target and emit pipelined Verilog;
3. lint with Verilator -Wall; 4. synthesise with Yosys synth_xilinx (7-series) for resources and
   co-simulate with Verilator against the C-simulation's vectors (testbench/cosim/stream_tb.cpp);
5. generate the whole-pipeline top level from DIR/pipeline.json (scripts/flow/top.py), lint it,
   synthesise its glue and co-simulate it on a whole frame against `render --mode fixed`
   (the vector set DIR/vectors/frame); generate its AXI4-Stream wrapper (scripts/flow/axi_stream.py),
   lint it (and with "axi_stream" in flow.json co-simulate the frame through it) and a FuseSoC core
   DIR/sss_top.core (scripts/flow/fusesoc.py);
6. write DIR/hls_report.json, DIR/hls_report.md and DIR/cosim_report.json, and last, when every
   check passed, DIR/SHA256SUMS over them and the Verilog (scripts/flow/files.py: what a cache of
   designs checks before it trusts the folder).

"trace" in flow.json (a unit's name or "top") dumps that bench's runs as FST waveforms into
DIR/cosim/<name>/; a run with a mismatch always gets one around its first mismatch.

With "rtl_frame" in flow.json only the Verilog and the whole-pipeline bench are built, and the
frame's L_sss from the RTL goes to the vector set DIR/top/l_sss (what `render --mode rtl` reads).

Usage: xls_flow.py DIR
"""
import concurrent.futures
import json
import os
import sys
import time

import xls

from flow import axi_stream, benches, files, four_state, fusesoc, ports, schema, synthesis, top, vectors, xls_units
from flow import report as report_tools


def vectors_dir(out, unit):
    return os.path.join(out, "vectors", unit)


def write_top(out, pipeline, report, verilog_paths):
    """DIR/verilog/sss_top.v from the schema, its slots from the lane's scheduled stages; returns
    ([the top and the support modules], parameters)."""
    stages = {name: report["units"][name]["stages"] for name in verilog_paths}
    # A unit's latency is its stages plus the flopped input (measured so in co-simulation): the
    # loop through a lane must hold at least that many pixels to take one item a cycle.
    lane_latency = sum(stages[n] + 1 for n in pipeline.lane_units)
    slots = pipeline.slots_for(lane_latency)
    fifo_log2 = top.clog2(max(stages[u.name] for u in pipeline.units_of("pass1")) + 4)
    # The output FIFO holds every pixel issued and not yet taken: on their way (the reads, then the
    # output stage) and in it.
    output_fifo_log2 = top.clog2(top.OUTPUT_READ_CYCLES + max(stages[u.name] for u in pipeline.units_of("output")) + 4)
    path = os.path.join(out, "verilog", "sss_top.v")
    open(path, "w").write(top.generate_top(pipeline, slots, fifo_log2, output_fifo_log2))
    return [path] + top.SUPPORT_MODULES, {"lanes": pipeline.top.lanes, "slots": slots, "lane_latency": lane_latency,
                                          "fifo_depth": 1 << fifo_log2, "output_fifo_depth": 1 << output_fifo_log2, "asl_depth": pipeline.top.asl_depth,
                                          "asl_capacity": pipeline.top.asl_capacity}


def main():
    if len(sys.argv) != 2:
        sys.exit(__doc__)
    out = sys.argv[1]
    flow = json.load(open(os.path.join(out, "flow.json")))
    pipeline = schema.load(os.path.join(out, "pipeline.json"))
    os.makedirs(os.path.join(out, "verilog"), exist_ok=True)
    os.makedirs(os.path.join(out, "yosys"), exist_ok=True)
    clock_ps, delay_model = flow["clock_ps"], flow["delay_model"]
    rtl_frame = flow.get("rtl_frame", False)
    trace = flow.get("trace", "")
    if trace and trace != "top" and trace not in pipeline.units:
        sys.exit("xls_flow: %s: trace '%s' is no unit and not 'top' (units: %s)"
                 % (os.path.join(out, "flow.json"), trace, ", ".join(pipeline.units)))
    report = {"scene": flow["scene"], "profile": flow["profile"], "clock_ps": clock_ps, "delay_model": delay_model,
              "multiplier_width": flow["multiplier_width"],
              "lanes": pipeline.top.lanes, "units": {}, "timings_s": {}}
    if flow.get("provenance"):
        report["provenance"] = flow["provenance"]
    started = time.time()
    verilog_paths = {}
    for traced in flow["units"]:
        name = traced["name"]
        t0 = time.time()
        ir = open(os.path.join(out, "ir", name + ".ir")).read()
        try:
            count, mismatches, first = xls_units.check_ir(ir, name, vectors.read(vectors_dir(out, name)), xls_units.JIT_VECTORS)
        except Exception as error:
            sys.exit("xls_flow: %s: the IR does not parse or run: %s" % (name, xls_units.first_line(error)))
        ir_opt = xls.optimize_ir(ir, name)
        open(os.path.join(out, "ir", name + ".opt.ir"), "w").write(ir_opt)
        verilog = xls_units.unit_verilog(ir_opt, name, clock_ps, delay_model)
        path = os.path.join(out, "verilog", name + ".v")
        open(path, "w").write(verilog)
        verilog_paths[name] = path
        stages = xls_units.stages_of(verilog)
        report["units"][name] = {
            "description": pipeline.unit(name).description, "trace_nodes": traced["trace_nodes"],
            "ir_check": {"vectors": count, "mismatches": mismatches, "first_mismatch": first},
            "stages": stages, "ii": 1, "clock_ps": clock_ps,
            "critical_path_ps": xls_units.critical_path_ps(ir_opt, name, stages, clock_ps, delay_model),
            "critical_path_note": "the shortest clock at which XLS schedules the unit in the same stages (%s); the "
                                  "API returns no schedule" % delay_model,
            "verilog": os.path.relpath(path, out), "lint": synthesis.lint(path, name)}
        report["timings_s"][name + "_ir_check_and_codegen"] = round(time.time() - t0, 2)
        print("xls_flow: %-20s %6d vectors, %d mismatches, %d stages" % (name, count, mismatches, stages), flush=True)
    top_paths, top_parameters = write_top(out, pipeline, report, verilog_paths)
    unit_files = list(verilog_paths.values())
    top_lint = synthesis.lint_files(top_paths + unit_files, "sss_top")
    frame_dir = os.path.join(out, flow["top_frame"]["vectors"])
    bench = lambda rtl_output=None: benches.top_cosimulation(os.path.join(out, "cosim", "top"), frame_dir, flow["top_frame"]["frame"],
                                                             top_paths + unit_files, {"LANES": pipeline.top.lanes}, rtl_output,
                                                             trace=trace == "top")
    if rtl_frame:
        t0 = time.time()
        result = bench(os.path.join(out, "top", "l_sss"))
        files.write_json(os.path.join(out, "top", "rtl_frame.json"), dict(result, parameters=top_parameters, lint=top_lint))
        print("xls_flow: sss_top frame: %d pixels in %d cycles, %d mismatches against the C-simulation (%.1f s)"
              % (result["pixels"], result["cycles"], result["mismatches"], time.time() - t0), flush=True)
        return
    wrapper_path = os.path.join(out, "verilog", "sss_top_axis.v")
    open(wrapper_path, "w").write(axi_stream.generate_wrapper(pipeline))
    wrapper = {"verilog": os.path.relpath(wrapper_path, out),
               "lint": synthesis.lint_files([wrapper_path] + top_paths + unit_files, "sss_top_axis"),
               "fusesoc_core": os.path.relpath(fusesoc.write_core(out, pipeline, unit_files, top_paths[0], wrapper_path,
                                                                  "sss_top for scene %s, profile %s" % (flow["scene"], flow["profile"])), out),
               "fusesoc_targets": list(fusesoc.TARGETS)}
    t0 = time.time()
    cosim = {"units": {}}
    with concurrent.futures.ThreadPoolExecutor(max_workers=os.cpu_count() or 2) as pool:
        synthesised = {name: pool.submit(synthesis.yosys_resources, path, name, os.path.join(out, "yosys", name + ".log"))
                       for name, path in verilog_paths.items()}
        unit_benches = {name: pool.submit(benches.cosimulate, path, name, vectors_dir(out, name), os.path.join(out, "cosim", name),
                                          name == trace)
                        for name, path in verilog_paths.items()} if flow.get("cosim", True) else {}
        routed = {name: pool.submit(synthesis.ecp5_place_and_route, path, name, os.path.join(out, "ecp5", name))
                  for name, path in verilog_paths.items()} if flow.get("ecp5", True) else {}
        # The glue at the flow's lanes and at one lane: its per-lane part scales the frame model.
        lanes = pipeline.top.lanes
        glue_lanes = sorted({1, lanes if lanes > 1 else 2})
        glue = {l: pool.submit(synthesis.glue_resources, top_paths, unit_files, l,
                               os.path.join(out, "yosys", "sss_top_glue_%d.log" % l)) for l in glue_lanes}
        glue_ecp5 = {l: pool.submit(synthesis.glue_resources, top_paths, unit_files, l, None,
                                    os.path.join(out, "ecp5", "sss_top_glue_%d" % l))
                     for l in glue_lanes} if flow.get("ecp5", True) else {}
        top_bench = pool.submit(bench) if flow.get("cosim", True) else None
        axi_bench = pool.submit(benches.top_cosimulation, os.path.join(out, "cosim", "axi_stream"), frame_dir,
                                flow["top_frame"]["frame"], [wrapper_path] + top_paths + unit_files, {"LANES": pipeline.top.lanes},
                                axi_stream=True) if flow.get("cosim", True) and flow.get("axi_stream") else None
        # Reset under four states (Icarus Verilog): no X on a valid, ready or done output.
        four_states = {name: pool.submit(four_state.check, name, [path], os.path.join(out, "four_state", name))
                       for name, path in verilog_paths.items()}
        four_states["sss_top"] = pool.submit(four_state.check, "sss_top", top_paths + unit_files,
                                             os.path.join(out, "four_state", "sss_top"), {"LANES": pipeline.top.lanes})
        # The whole top, all lanes, RAMs and control, synthesised, placed and routed (slow).
        top_routed = pool.submit(synthesis.ecp5_place_and_route, top_paths[0], "sss_top", os.path.join(out, "ecp5", "sss_top"),
                                 top_paths[1:] + unit_files, seeds=tuple(range(1, flow.get("route_seeds", 1) + 1)),
                                 router="router2", route_timeout_s=flow.get("route_timeout_s") or None) if flow.get("route_top") else None
        for name in verilog_paths:
            kernel = report["units"][name]
            kernel["resources_xc7"] = synthesised[name].result()
            kernel["yosys_log"] = os.path.join("yosys", name + ".log")
            kernel["four_state_reset"] = four_states[name].result()
            if name in routed:
                kernel["ecp5"] = routed[name].result()
                print("xls_flow: %-20s ECP5 fmax %.1f MHz" % (name, kernel["ecp5"]["fmax_mhz"] or 0), flush=True)
            if name not in unit_benches:
                continue
            result = unit_benches[name].result()
            cosim["units"][name] = result
            kernel["latency_cycles"] = result["latency_cycles"]
            kernel["ii"] = round(1.0 / result["items_per_cycle"]) if result["items_per_cycle"] else None
            print("xls_flow: %-20s co-simulation %d vectors, %d mismatches, latency %d cycles, %.3f items/cycle"
                  % (name, result["vectors"], result["mismatches"], result["latency_cycles"], result["items_per_cycle"]),
                  flush=True)
            if result["mismatches"]:
                print("xls_flow: %-20s first mismatch: %s" % (name, report_tools.describe_mismatch(result["first_mismatch"])),
                      flush=True)
        glue_result = {l: {"xc7": glue[l].result(), "ecp5": glue_ecp5[l].result() if l in glue_ecp5 else None} for l in glue_lanes}
        top_result = top_bench.result() if top_bench else None
        axi_result = axi_bench.result() if axi_bench else None
        try:
            top_routed_result = top_routed.result() if top_routed else None
        except RuntimeError as error:  # a tool's failure, said plainly (no report: the design has no clock)
            sys.exit("xls_flow: sss_top: %s" % error)
    report["timings_s"]["yosys_cosim_ecp5"] = round(time.time() - t0, 2)
    report["kernels"] = {name: report_tools.roll_up(report["units"], units) for name, units in pipeline.kernels.items()}
    report["top"] = report_tools.top_level(pipeline, report["units"], pipeline.top.lanes, glue_result, top_parameters, top_lint,
                                           top_result)
    report["top"]["axi_stream"] = wrapper
    report["top"]["four_state_reset"] = four_states["sss_top"].result()
    if top_routed_result:
        report["top"]["ecp5_routed"] = top_routed_result
        print("xls_flow: %-20s routed on the LFE5U-85F: %.1f MHz, %s %% of its LUT4/FF/MULT18/DP16KD (%.0f s)"
              % ("sss_top", top_routed_result["fmax_mhz"] or 0, "/".join(str(v) for v in top_routed_result["utilisation_percent"].values()),
                 top_routed_result["seconds"]), flush=True)
        if len(top_routed_result["seeds"]) > 1:
            print("xls_flow: %-20s placements: %s; seed %d kept" % ("sss_top", synthesis.placements(top_routed_result["seeds"]),
                                                                   top_routed_result["seed"]), flush=True)
    if top_result:
        cosim["top"] = top_result
        print("xls_flow: %-20s co-simulation of a %dx%d frame: %d pixels, %d mismatches, %d cycles, %.2f pixel-entry pairs/cycle"
              % ("sss_top", top_result["frame"]["width"], top_result["frame"]["height"], top_result["pixels"],
                 top_result["mismatches"], top_result["cycles"], top_result["pairs_per_cycle"]), flush=True)
        if top_result["mismatches"]:
            print("xls_flow: %-20s first mismatch: %s" % ("sss_top", report_tools.describe_mismatch(top_result["first_mismatch"])),
                  flush=True)
    if axi_result:
        cosim["axi_stream"] = axi_result
        wrapper["cosimulation"] = {k: axi_result[k] for k in ("pixels", "cycles", "mismatches", "tlast_errors", "framing_error")}
        print("xls_flow: %-20s co-simulation of the frame through the AXI4-Stream wrapper: %d pixels, %d mismatches, "
              "%d tlast errors" % ("sss_top_axis", axi_result["pixels"], axi_result["mismatches"], axi_result["tlast_errors"]),
              flush=True)
    if cosim["units"]:
        cosim["kernels"] = {name: report_tools.roll_up_cosim(cosim["units"], units) for name, units in pipeline.kernels.items()}
        files.write_json(os.path.join(out, "cosim_report.json"), cosim)
    report["frame_model"] = report_tools.frame_model(pipeline, report, flow["frame"])
    for entry in list(report["units"].values()) + list(report["kernels"].values()) + [report["top"]]:
        report_tools.add_percentages(entry)
    report["ports"] = ports.port_maps(pipeline)
    report["cosimulation"] = report_tools.cosimulation_summary(cosim)
    report["waveforms"] = report_tools.waveforms(report["cosimulation"])
    report["timings_s"]["total"] = round(time.time() - started, 2)
    files.write_json(os.path.join(out, "hls_report.json"), report)
    report_tools.write_markdown(report, os.path.join(out, "hls_report.md"))
    failed = [n for n, k in report["units"].items()
              if k["ir_check"]["mismatches"] or not k["lint"]["clean"] or cosim["units"].get(n, {}).get("mismatches")
              or not k["four_state_reset"]["clean"]]
    if not top_lint["clean"] or (top_result and top_result["mismatches"]) or not report["top"]["four_state_reset"]["clean"]:
        failed.append("sss_top")
    if not wrapper["lint"]["clean"] or (axi_result and axi_result["mismatches"]):
        failed.append("sss_top_axis")
    print("xls_flow: wrote %s/hls_report.json and hls_report.md (%.1f s)" % (out, report["timings_s"]["total"]))
    if failed:
        sys.exit("xls_flow: IR or co-simulation mismatches, lint warnings or X after reset, in: " + ", ".join(failed))
    # Last, and only for a design that passed: the folder is complete (a cache reads it back).
    results = ["flow.json", "pipeline.json", "hls_report.json", "hls_report.md"] + (["cosim_report.json"] if cosim["units"] else [])
    files.write_manifest(out, results + [os.path.relpath(p, out) for p in list(verilog_paths.values()) + top_paths[:1] + [wrapper_path]])


if __name__ == "__main__":
    main()
