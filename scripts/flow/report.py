"""The HLS report: the units, the design card's kernels as chains of units, the whole pipeline
(the units' sums plus the top's own logic), resources also as a share of one LFE5U-85F and one
XC7K325T, the co-simulation's results and throughput, the port maps, and the frame-time model
from the schema's cycle model at the routed clock (or, without place and route, at the XLS clock
target, an estimate); DIR/hls_report.json and a readable DIR/hls_report.md."""
import os

from . import benches, files, ports
from .synthesis import LFE5U_85F, XC7K325T, percent_of_part, placements


RESOURCE_KEYS = ("lut", "ff", "dsp", "bram")
ECP5_KEYS = ("lut4", "ff", "mult18x18d", "dp16kd")


def roll_up(units, names, copies=None):
    """A kernel made of units chained one after the other: latencies and resources add up,
    throughput is the slowest unit's, the clock the slowest unit's fmax."""
    copies = copies or {}
    parts = [units[n] for n in names]
    count = lambda n: copies.get(n, 1)
    result = {
        "units": names,
        "stages": sum(p["stages"] for p in parts),
        "latency_cycles": sum(p.get("latency_cycles") or 0 for p in parts),
        "ii": max(p.get("ii") or 1 for p in parts),
        "clock_ps": parts[0]["clock_ps"],
        "critical_path_ps": max((p["critical_path_ps"] for p in parts if p["critical_path_ps"]), default=None),
        "ir_check": {"vectors": sum(p["ir_check"]["vectors"] for p in parts),
                     "mismatches": sum(p["ir_check"]["mismatches"] for p in parts)},
        "lint": {"clean": all(p["lint"]["clean"] for p in parts)},
        "resources_xc7": {k: sum(count(n) * units[n]["resources_xc7"][k] for n in names) for k in RESOURCE_KEYS},
    }
    result.update(result["resources_xc7"])
    if all(p.get("ecp5") for p in parts):
        result["ecp5"] = {k: sum(count(n) * units[n]["ecp5"][k] for n in names) for k in ECP5_KEYS}
        result["ecp5"]["fmax_mhz"] = min(p["ecp5"]["fmax_mhz"] for p in parts)
        result["fmax_mhz"] = result["ecp5"]["fmax_mhz"]
    return result


def glue_model(glue, lanes):
    """The top's own logic as fixed + per-lane parts, from its synthesis at 1 and at L lanes."""
    other = max(l for l in glue if l != 1)
    model = {}
    for family in ("xc7", "ecp5"):
        if glue[1][family] is None:
            continue
        keys = [k for k, v in glue[1][family].items() if isinstance(v, int)]
        per_lane = {k: (glue[other][family][k] - glue[1][family][k]) / (other - 1) for k in keys}
        model[family] = {"fixed": {k: glue[1][family][k] - per_lane[k] for k in keys}, "per_lane": per_lane}
    return model


def top_level(pipeline, units, lanes, glue, parameters, lint_result, cosim_result):
    """The whole pipeline, sss_top: pass 1 (sampler, compactor), `lanes` accumulator lanes and one
    output stage, plus the top's own logic (the ASL RAM, the FIFOs, the lanes' pixel and B
    buffers, the control), synthesised with the units as black boxes and added to their sums."""
    names = list(pipeline.units)
    top = roll_up(units, names, {n: lanes for n in pipeline.lane_units})
    own = glue[lanes]
    top["glue_xc7"] = {k: own["xc7"][k] for k in RESOURCE_KEYS + ("lutram_luts",)}
    top["resources_xc7"] = {k: top["resources_xc7"][k] + own["xc7"][k] for k in RESOURCE_KEYS}
    top.update(top["resources_xc7"])
    if own["ecp5"] and top.get("ecp5"):
        top["glue_ecp5"] = {k: own["ecp5"][k] for k in ECP5_KEYS}
        for k in ECP5_KEYS:
            top["ecp5"][k] += own["ecp5"][k]
    top["glue_model"] = glue_model(glue, lanes)
    top["lanes"] = lanes
    top["parameters"] = parameters
    top["lint"] = lint_result
    top["verilog"] = ["verilog/sss_top.v", "hls/rtl/sss_fifo.v", "hls/rtl/sss_asl_ram.v"]
    top["yosys_log"] = os.path.join("yosys", "sss_top_glue_%d.log" % lanes)  # the units' logs are theirs
    if cosim_result:
        top["latency_cycles"] = cosim_result["latency_cycles"]
        top["frame_cycles_measured"] = {"frame": cosim_result["frame"], "pixels": cosim_result["pixels"],
                                        "asl_count": cosim_result["asl_count"], "cycles": cosim_result["cycles"]}
    top["note"] = ("resources: the units' sums (lane units x lanes) plus the top's own logic; fmax: the slowest unit's "
                   "routed ECP5 clock (the top's own logic, counters and FIFOs, is not placed and routed on its own)")
    return top


def roll_up_cosim(units, names):
    parts = [units[n] for n in names]
    return {"units": names, "vectors": sum(p["vectors"] for p in parts), "mismatches": sum(p["mismatches"] for p in parts),
            "cycles": sum(p["cycles"] for p in parts), "items_per_cycle": min(p["items_per_cycle"] for p in parts),
            "latency_cycles": sum(p["latency_cycles"] for p in parts)}


# The devices the model checks a design against: (LUT, FF, multipliers, block RAMs).
DEVICES = {
    "LFE5U-85F": {"lut": LFE5U_85F["lut4"], "ff": LFE5U_85F["ff"], "mult": LFE5U_85F["mult18x18d"], "bram": LFE5U_85F["dp16kd"],
                  "units": "LUT4, FF, MULT18X18D, DP16KD"},
    "XC7K325T": {"lut": XC7K325T["lut"], "ff": XC7K325T["ff"], "mult": XC7K325T["dsp"], "bram": XC7K325T["bram"],
                 "units": "LUT6, FF, DSP48E1, RAMB18E1"},
}


def add_percentages(entry):
    """A unit's, kernel's or the top's resources also as a share of the parts: xc7 of the
    XC7K325T, ECP5 of the LFE5U-85F."""
    entry["resources_xc7_percent_of_XC7K325T"] = percent_of_part(entry["resources_xc7"], XC7K325T)
    if entry.get("ecp5"):
        entry["ecp5"]["utilisation_percent"] = percent_of_part(entry["ecp5"], LFE5U_85F)
# The seed paper's Table 1 (Java, one thread, Core 2 Quad Q9650, 512x512): seconds per frame.
PAPER_TABLE1 = {"bunny_without_sss_s": 3.497, "bunny_s": 6.775, "bunny_without_rd_table_s": 47.525,
                "bunny_2_lights_s": 10.427, "bunny_3_lights_s": 12.330, "buddha_s": 11.787, "lucy_s": 14.674}


def pipeline_resources(pipeline, units, top, family, lanes):
    """The whole pipeline's resources at `lanes` lanes on a device family ("XC7K325T" or
    "LFE5U-85F"): each lane has its own accumulator step (with its Rd ROM read) and its buffers in
    the top; the output stage, pass 1, the ASL RAM and the control are there once. None when the
    family's figures were not measured."""
    if family == "LFE5U-85F":
        get = lambda x: {"lut": x["ecp5"]["lut4"], "ff": x["ecp5"]["ff"], "mult": x["ecp5"]["mult18x18d"],
                         "bram": x["ecp5"]["dp16kd"]}
        glue = top["glue_model"].get("ecp5")
        names = {"lut": "lut4", "ff": "ff", "mult": "mult18x18d", "bram": "dp16kd"}
    else:
        get = lambda x: {"lut": x["resources_xc7"]["lut"], "ff": x["resources_xc7"]["ff"],
                         "mult": x["resources_xc7"]["dsp"], "bram": x["resources_xc7"]["bram"]}
        glue = top["glue_model"].get("xc7")
        names = {"lut": "lut", "ff": "ff", "mult": "dsp", "bram": "bram"}
    if glue is None or (family == "LFE5U-85F" and not all(x.get("ecp5") for x in units.values())):
        return None
    total = {key: glue["fixed"][names[key]] + lanes * glue["per_lane"][names[key]] for key in names}
    for name, x in units.items():
        copies = lanes if name in pipeline.lane_units else 1
        for key, value in get(x).items():
            total[key] += copies * value
    return {key: int(round(v)) for key, v in total.items()}


def frame_model(pipeline, report, frame):
    """Frame time from the whole pipeline's cycle model (checked against the co-simulated frame
    of sss_top) at the routed clock: the whole top's, else the slowest unit's ECP5 place-and-route
    fmax (the design runs on one clock). Without place and route (--no-ecp5) the clock is the XLS
    clock target, and without co-simulation a unit's latency is its stages plus the flopped input:
    both estimates, and labelled so."""
    k = report["units"]
    top = report["top"]
    fmax = [x["ecp5"]["fmax_mhz"] for x in k.values() if x.get("ecp5") and x["ecp5"].get("fmax_mhz")]
    routed = top.get("ecp5_routed") or {}
    estimated = []
    if routed.get("fmax_mhz"):
        clock_mhz = routed["fmax_mhz"]
        clock_source = "the whole top's ECP5 (LFE5U-85F) place-and-route fmax at %d lanes" % report["lanes"]
    elif fmax:
        clock_mhz = min(fmax)
        clock_source = "slowest kernel's ECP5 (LFE5U-85F) place-and-route fmax"
    else:
        clock_mhz = 1e6 / report["clock_ps"]
        clock_source = ("estimate: the XLS clock target (%d ps, %s delay model), not a routed clock (run without --no-ecp5 "
                        "for one)" % (report["clock_ps"], report["delay_model"]))
        estimated.append("clock")
    if all("latency_cycles" in x for x in k.values()):
        latency = {name: x["latency_cycles"] for name, x in k.items()}
        latency_source = "co-simulated"
    else:  # as write_top sizes the lanes' slots (xls_flow.py)
        latency = {name: x["stages"] + 1 for name, x in k.items()}
        latency_source = "estimate: each unit's stages + 1 (the flopped input), not co-simulated"
        estimated.append("latency")
    lanes, slots = report["lanes"], top["parameters"]["slots"]
    cycles = lambda l, pixels=frame["visible_pixels"]: pipeline.frame_cycles(latency, frame["stl_count"], frame["asl_count"],
                                                                              pixels, l, slots)
    pass1, pass2 = cycles(lanes)
    frame_ms = (pass1 + pass2) / (clock_mhz * 1e3)
    check = None
    measured = top.get("frame_cycles_measured")
    if measured:
        modelled = sum(pipeline.frame_cycles(latency, frame["stl_count"], measured["asl_count"], measured["pixels"], lanes, slots))
        check = dict(measured, modelled_cycles=modelled,
                     error_percent=round(100.0 * (modelled - measured["cycles"]) / measured["cycles"], 3))

    usage = lambda family, lanes_count: pipeline_resources(pipeline, k, top, family, lanes_count)

    def fits(family, lanes_count):
        u = usage(family, lanes_count)
        return u is not None and all(u[key] <= DEVICES[family][key] for key in ("lut", "ff", "mult", "bram"))

    fps_with = lambda l: clock_mhz * 1e6 / sum(cycles(l))
    lanes_for_60 = next((l for l in range(1, 4097) if fps_with(l) >= 60.0), None)
    best = {}
    for family in DEVICES:
        fitting = [l for l in range(1, 1025) if fits(family, l)]
        if fitting:
            l = max(fitting)
            u = usage(family, l)
            limits = [key for key in ("lut", "ff", "mult", "bram") if usage(family, l + 1)[key] > DEVICES[family][key]]
            best[family] = {"lanes": l, "fps": round(fps_with(l), 2), "usage": u, "limited_by": limits,
                            "units": DEVICES[family]["units"]}
    return {
        "scene": frame["scene"], "width": frame["width"], "height": frame["height"], "lights": frame["lights"],
        "visible_pixels": frame["visible_pixels"], "stl_count": frame["stl_count"], "asl_count": frame["asl_count"],
        "lanes": lanes, "slots": slots, "clock_ps": round(1e6 / clock_mhz), "clock_mhz": round(clock_mhz, 2),
        "clock_source": clock_source, "latency_source": latency_source, "estimated": estimated,
        "pass1_cycles": pass1, "pass2_cycles": pass2, "frame_ms": round(frame_ms, 3), "fps": round(1000.0 / frame_ms, 2),
        "cycle_model_check": check,
        "lanes_for_60_fps": lanes_for_60, "best_within_one_device": best,
        "csim_float_ms": round(frame["csim_float_ms"], 1), "paper_table1": PAPER_TABLE1,
        "usage_at_model_lanes": {family: usage(family, lanes) for family in DEVICES},
    }


def with_percent(value, percent):
    return "%d (%.2f %%)" % (value, percent)


def resources_table(report):
    """The units, the kernels (bold) and the top, each resource with its share of the part."""
    lines = ["| kernel | stages | latency (cycles) | II | critical path ps | IR check (vectors / mismatches) | lint | LUT | FF | DSP | BRAM18 | ECP5 fmax MHz | LUT4 | FF | MULT18 | DP16KD |",
             "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|"]
    rows = (list(report["units"].items()) + [("**" + n + "**", v) for n, v in report["kernels"].items()]
            + [("**top (%d lanes)**" % report["top"]["lanes"], report["top"])])
    for name, k in rows:
        r, rp = k["resources_xc7"], k["resources_xc7_percent_of_XC7K325T"]
        e = k.get("ecp5") or {}
        ecp5 = ["%.1f" % e["fmax_mhz"] if e.get("fmax_mhz") else "-"] + (
            [with_percent(e[key], e["utilisation_percent"][key]) for key in ECP5_KEYS] if e else ["-"] * 4)
        lines.append("| %s | %d | %s | %d | %s | %d / %d | %s | %s | %s |" % (
            name, k["stages"], k.get("latency_cycles", "-"), k["ii"] or 1, k.get("critical_path_ps") or "-",
            k["ir_check"]["vectors"], k["ir_check"]["mismatches"], "clean" if k["lint"]["clean"] else "warnings",
            " | ".join(with_percent(r[key], rp[key]) for key in RESOURCE_KEYS), " | ".join(ecp5)))
    return lines


def bench_waveforms(result):
    """The FST files of a bench's runs: whole runs (--trace) and windows around a first mismatch."""
    files = []
    for label, run in result["runs"].items():
        if run.get("waveform"):
            files.append({"run": label, "fst": run["waveform"], "cycles": "all"})
        if run.get("mismatch_waveform"):
            w = run["mismatch_waveform"]
            files.append({"run": label, "fst": w["fst"], "cycles": [w["first_cycle"], w["last_cycle"]]})
    return files


def cosimulation_summary(cosim):
    """What hls_report shows of cosim_report.json: per unit its full-rate throughput and both runs'
    mismatches, the whole top's frame (and through the AXI4-Stream wrapper), the waveforms and the
    first mismatch field by field."""
    keys = ("vectors", "mismatches", "latency_cycles", "items_per_cycle", "cycles", "first_mismatch")
    summary = {"units": {name: dict({k: c[k] for k in keys}, waveforms=bench_waveforms(c)) for name, c in cosim["units"].items()}}
    for name, key in (("sss_top", "top"), ("sss_top_axis", "axi_stream")):
        if cosim.get(key):
            t = cosim[key]
            summary[name] = dict({k: t[k] for k in ("frame", "pixels", "asl_count", "pairs_per_cycle") + keys},
                                 waveforms=bench_waveforms(t))
    return summary


def waveforms(summary):
    """Every FST file the benches wrote, relative to DIR."""
    benches = list(summary["units"].values()) + [summary[k] for k in ("sss_top", "sss_top_axis") if k in summary]
    return [w["fst"] for b in benches for w in b["waveforms"]]


def waveform_list(bench):
    return ", ".join("`%s`%s" % (w["fst"], "" if w["cycles"] == "all" else " (cycles %d-%d)" % tuple(w["cycles"]))
                     for w in bench["waveforms"]) or "-"


def describe_mismatch(first):
    if not first:
        return "see the bench's messages"
    fields = "; ".join("%s %s: expected %s (%.6g) received %s (%.6g)" % (f["name"], f["format"], f["expected"],
                                                                           f["expected_value"], f["received"], f["received_value"])
                       for f in first["fields"] if f["differs"])
    return "record %d at cycle %d: %s" % (first["vector"], first["cycle"], fields or first["what"])


def cosimulation_section(summary):
    lines = ["", "## Co-simulation (Verilator against the C-simulation, bit for bit)", "",
             "Each bench runs at full rate (cycles, latency and items/cycle below), with random valid gaps and a "
             "reset mid-stream (the top with random backpressure on l_sss_out too; a unit has no ready to stall it), and at full rate from random initial register and memory values "
             "(Verilator --x-initial unique --x-assign unique; seeds %s for a unit, %s for the top); mismatches count every "
             "run." % (",".join(map(str, benches.X_SEEDS)), ",".join(map(str, benches.X_SEEDS[:2]))), "",
             "| unit | vectors | mismatches | latency (cycles) | items/cycle | cycles | waveforms |", "|---|---|---|---|---|---|---|"]
    for name, c in summary["units"].items():
        lines.append("| %s | %d | %d | %d | %.3f | %d | %s |" % (name, c["vectors"], c["mismatches"], c["latency_cycles"],
                                                               c["items_per_cycle"], c["cycles"], waveform_list(c)))
    tops = [(name, summary[name]) for name in ("sss_top", "sss_top_axis") if name in summary]
    if tops:
        lines += ["", "| whole pipeline | frame | pixels | ASL | cycles | pairs/cycle | first L_sss (cycles) | mismatches | waveforms |",
                  "|---|---|---|---|---|---|---|---|---|"]
        for name, t in tops:
            lines.append("| %s | %dx%d | %d | %d | %d | %.2f | %d | %d | %s |" % (
                name, t["frame"]["width"], t["frame"]["height"], t["pixels"], t["asl_count"], t["cycles"],
                t["pairs_per_cycle"], t["latency_cycles"], t["mismatches"], waveform_list(t)))
    for name, c in list(summary["units"].items()) + tops:
        if c["mismatches"]:
            lines += ["", "**%s: %d mismatches.** First: %s" % (name, c["mismatches"], describe_mismatch(c["first_mismatch"]))]
    return lines


def four_state_section(report):
    """The reset check under four states (Icarus Verilog), per unit and for the top."""
    checks = [(name, unit["four_state_reset"]) for name, unit in report["units"].items() if "four_state_reset" in unit]
    if "four_state_reset" in report["top"]:
        checks.append(("sss_top", report["top"]["four_state_reset"]))
    if not checks:
        return []
    lines = ["", "## Reset under four states (Icarus Verilog)", "",
             "Held in reset %d cycles with every data input X, then watched %d cycles: no valid, ready or done output may "
             "be X or Z." % (checks[0][1]["reset_cycles"], checks[0][1]["watched_cycles"]), "",
             "| module | outputs watched | result |", "|---|---|---|"]
    for name, c in checks:
        lines.append("| %s | %s | %s |" % (name, ", ".join(c["watched"]), "clean" if c["clean"] else "; ".join(c["messages"][:3])))
    return lines


def device_usage(family, usage):
    """A whole pipeline's LUT/FF/multipliers/block RAMs with their share of the device."""
    return ", ".join(with_percent(usage[key], 100.0 * usage[key] / DEVICES[family][key]) for key in ("lut", "ff", "mult", "bram"))


def frame_model_section(m):
    estimate = " **An estimate**: the %s %s not measured." % (" and the ".join(m["estimated"]), "are" if len(m["estimated"]) > 1 else "is") \
        if m["estimated"] else ""
    lines = ["", "## Frame-time model", "",
             "Scene `%s` %dx%d, %d light(s): %d visible pixels, STL %d, ASL %d; clock %.1f MHz (%s); unit latencies: %s.%s"
             % (m["scene"], m["width"], m["height"], m["lights"], m["visible_pixels"], m["stl_count"], m["asl_count"],
                m["clock_mhz"], m["clock_source"], m["latency_source"], estimate), "",
             "| lanes | pass-1 cycles | pass-2 cycles | frame ms | fps |", "|---|---|---|---|---|",
             "| %d | %d | %d | %.3f | %.2f |" % (m["lanes"], m["pass1_cycles"], m["pass2_cycles"], m["frame_ms"], m["fps"]),
             "", "The cycle model against the co-simulated frame: %s." % (
                 "%d modelled, %d measured (%+.3f %%)" % (m["cycle_model_check"]["modelled_cycles"], m["cycle_model_check"]["cycles"],
                                                          m["cycle_model_check"]["error_percent"])
                 if m["cycle_model_check"] else "not co-simulated"),
             "", "60 fps needs %s lanes. Best within one device:" % m["lanes_for_60_fps"], ""]
    for family, b in m["best_within_one_device"].items():
        lines.append("* %s: %d lanes, %.1f fps (limited by %s; %s: %s)" % (family, b["lanes"], b["fps"],
                                                                         ", ".join(b["limited_by"]) or "-", b["units"],
                                                                         device_usage(family, b["usage"])))
    at_model = ["%s %s" % (family, device_usage(family, u)) for family, u in m["usage_at_model_lanes"].items() if u]
    if at_model:
        lines += ["", "At the model's %d lanes (LUT, FF, multipliers, block RAMs): %s." % (m["lanes"], "; ".join(at_model))]
    return lines + ["", "C-simulation (float mode) of the same frame: %.0f ms. The paper's Table 1 (Java, 512x512): "
                    "bunny %.3f s with subsurface scattering." % (m["csim_float_ms"], PAPER_TABLE1["bunny_s"])]


def write_markdown(report, path):
    provenance = report.get("provenance")
    lines = ["# HLS report", ""]
    if provenance:
        lines += ["Made by " + ", ".join("%s `%s`" % kv for kv in provenance.items()) + ".", ""]
    lines += ["Scene `%s`, profile `%s`, clock target %d ps (%s delay model), Yosys synth_xilinx (7-series; %% of one XC7K325T: "
              "203,800 LUT, 407,600 FF, 840 DSP48E1, 890 RAMB18 = 445 RAMB36); ECP5 columns from nextpnr on an LFE5U-85F "
              "(%% of its 83,640 LUT4, 83,640 FF, 156 MULT18X18D, 208 DP16KD; a unit's figures include its pin harness). The units "
              "first, then the design card's kernels as chains of units (**bold**; the accumulator includes its lane's Rd ROM "
              "units) and the whole pipeline." % (report["scene"], report["profile"], report["clock_ps"], report["delay_model"]), ""]
    lines += resources_table(report)
    top = report["top"]
    p = top["parameters"]
    glue, glue_percent = top["glue_xc7"], percent_of_part(top["glue_xc7"], XC7K325T)
    lines += ["", "## Whole pipeline (sss_top)", "",
              "%d lanes x %d slots (a lane interleaves %d pixels, so B's loop through its %d-cycle chain takes an item a "
              "cycle), an ASL RAM of %d words (capacity %d), pass-1 FIFOs of %d. Lint: %s. The top's own logic (ASL RAM, "
              "FIFOs, lane buffers, control) adds %s LUT, %s FF, %s BRAM18 (7-series, %% of the XC7K325T) to the units."
              % (p["lanes"], p["slots"], p["slots"], p["lane_latency"], p["asl_depth"], p["asl_capacity"], p["fifo_depth"],
                 "clean" if top["lint"]["clean"] else "warnings", with_percent(glue["lut"], glue_percent["lut"]),
                 with_percent(glue["ff"], glue_percent["ff"]), with_percent(glue["bram"], glue_percent["bram"]))]
    routed = top.get("ecp5_routed")
    if routed:
        u = routed["utilisation_percent"]
        lines += ["", "Routed whole on the LFE5U-85F: %.1f MHz; %s LUT4, %s FF, %s MULT18X18D, %s DP16KD." % (
            routed["fmax_mhz"] or 0, *(with_percent(routed[key], u[key]) for key in ECP5_KEYS))]
        if len(routed.get("seeds", [])) > 1:
            lines[-1] += " The fastest of %d placements (nextpnr seed %d): %s." % (len(routed["seeds"]), routed["seed"],
                                                                                  placements(routed["seeds"]))
    wrapper = top.get("axi_stream")
    if wrapper:
        lines += ["", "AXI4-Stream wrapper `sss_top_axis` (`%s`): lint %s; FuseSoC core `%s` (targets %s)."
                  % (wrapper["verilog"], "clean" if wrapper["lint"]["clean"] else "warnings", wrapper["fusesoc_core"],
                     ", ".join(wrapper["fusesoc_targets"]))]
    if report["cosimulation"]["units"] or "sss_top" in report["cosimulation"]:
        lines += cosimulation_section(report["cosimulation"])
    lines += four_state_section(report)
    if report.get("frame_model"):
        lines += frame_model_section(report["frame_model"])
    lines += ["", "## Port maps", "",
              "Every bus with its fields (element 0 in the most significant bits; format s/u<integer bits>.<fraction bits>, "
              "the integer bits include the sign) and where the top takes each input from.", ""]
    maps = report["ports"]
    lines += ports.markdown("sss_top", maps["sss_top"]) + ports.markdown("sss_top_axis", maps["sss_top_axis"])
    for name, unit_ports in maps["units"].items():
        lines += ports.markdown(name, unit_ports)
    lines += ["Timings (s): " + ", ".join("%s %.1f" % kv for kv in report["timings_s"].items()), ""]
    files.write_text(path, "\n".join(lines))
