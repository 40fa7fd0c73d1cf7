#!/usr/bin/env python3
"""Sweep the knobs that trade speed for accuracy in the C-simulation: Rd table size, address
mapping, interpolation, STL size and sampling strategy, ASL threshold, fixed-point profile and the
fraction bits of each stage (profiles derived from the default one, written to DIR/profiles); with
--resources also the lanes, whose frame rate and resources follow from each design's report. Each configuration is one
`sss render --compare reference`; one reference render serves them all (its cache key ignores
the approximations). Runs in parallel, shows progress, resumes without redoing finished points.
Each row has the SSS term's relative RMSE and per-pixel relative error percentiles and the beauty
image's mean FLIP against the reference.

Writes DIR/results.csv, DIR/results.json and plots: DIR/error_vs_table_size.png,
DIR/error_vs_stl_size.png, DIR/error_vs_sampling.png, DIR/error_vs_time.png (with the Pareto
front), DIR/table_size_strip.png and, with --resources, DIR/error_vs_luts.png and
DIR/error_vs_fps.png.

Usage: sweep.py SSS DIR [--quick] [--resources] [--scene S[,S..]] [--jobs N] [--scheduler ADDRESS] [--only REGEX]
(several scenes: DIR/<scene>/ each)

The renders and designs are Dask tasks (flow/cluster.py): on a LocalCluster of --jobs worker
processes, or on the workers of the scheduler at ADDRESS, which must see DIR and SSS at the same
paths. A task that fails is recorded in results.csv (column "failed") with its message, the sweep
goes on, and exits 1 at the end.

Resuming: a finished render or design is reused only when its folder's SHA256SUMS vouches for
every file (scripts/flow/files.py); one that a killed run left unfinished, or that was damaged
since, is done again, so a resumed sweep writes the same results.csv as one never interrupted.
"""
import argparse
import csv
import io
import json
import os
import re
import subprocess
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.image as mpimg  # noqa: E402
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import flip_evaluator  # noqa: E402

from flow import cluster, files, report as flow_report, schema  # noqa: E402  (the cycle model and resources per lane count)


def configurations(quick):
    sizes = [16, 32, 64, 128, 256, 1024, 4096] if quick else [16, 24, 32, 48, 64, 96, 128, 192, 256, 512, 1024, 2048, 4096]
    configs = []
    for size in sizes:
        for mapping in ("r", "r2", "log_r2"):
            configs.append({"mode": "float", "table_size": size, "table_mapping": mapping})
    for size in (32, 128, 1024):
        configs.append({"mode": "float", "table_size": size, "table_mapping": "r", "interpolate": True})
    for stl in ([64, 256, 1024, 2048] if quick else [32, 64, 128, 256, 512, 1024, 2048]):
        configs.append({"mode": "float", "stl_size": stl})
    # Sampling matters only when the mesh has more vertices than the STL holds (the default
    # scene has 1910): at 512 entries each strategy picks a different quarter of them.
    for sampling in (["linear", "grid"] if quick else ["linear", "random", "grid", "normal", "grid+normal"]):
        configs.append({"mode": "float", "stl_size": 512, "sampling": sampling})
    for threshold in (0.05, 0.2, 0.5):
        configs.append({"mode": "float", "threshold": threshold})
    for profile in ("default", "wide"):
        configs.append({"mode": "fixed", "profile": profile})
    for stage in WIDTH_STAGES:
        for delta in ([-4] if quick else [-8, -4, 4]):
            configs.append({"mode": "fixed", "widths": "%s%+d" % (stage, delta)})
    return configs


# The stages whose fraction bits the sweep narrows and widens, as the profile formats each moves.
WIDTH_STAGES = {
    "sampler": ["sampler.normal", "sampler.intensity", "sampler.cos", "sampler.fresnel", "sampler.weight",
                "sampler.light_term", "sampler.irradiance", "compactor.area", "compactor.flux"],
    "position": ["sampler.position", "accumulator.position", "rd_rom.radius"],
    "rd_entry": ["rd_rom.entry"],
    "accumulator": ["accumulator.distance2", "accumulator.sum", "accumulator.sum_out", "accumulator.radiance"],
}


def width_profile(out, widths):
    """Writes DIR/profiles/WIDTHS.json: the default profile with the fraction bits of one stage
    moved by a signed count ("rd_entry-4"), and returns its path."""
    stage, delta = re.fullmatch(r"(\w+)([+-]\d+)", widths).groups()
    profile = json.load(open(os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "data", "profiles",
                                          "default.json")))
    profile["name"] = "default_" + widths
    profile["description"] = "The default profile with %s fraction bits on %s" % (delta, ", ".join(WIDTH_STAGES[stage]))
    for key in WIDTH_STAGES[stage]:
        profile["formats"][key]["frac"] += int(delta)
    path = os.path.join(out, "profiles", widths + ".json")
    os.makedirs(os.path.dirname(path), exist_ok=True)
    if not os.path.exists(path):
        files.write_json(path, profile)
    return os.path.abspath(path)


def config_id(config):
    return "_".join("%s-%s" % (k, v) for k, v in sorted(config.items()))


def arguments(config, out):
    args = ["--mode", config["mode"]]
    if "widths" in config:
        args += ["--profile", width_profile(out, config["widths"])]
    for key, flag in (("table_size", "--table-size"), ("table_mapping", "--table-mapping"), ("stl_size", "--stl-size"),
                      ("sampling", "--sampling"), ("threshold", "--threshold"), ("profile", "--profile")):
        if key in config:
            args += [flag, str(config[key])]
    if config.get("interpolate"):
        args.append("--interpolate")
    return args


def reusable(directory, what):
    """True when the folder of an earlier run holds a complete result (its SHA256SUMS vouches for
    every file); a damaged one is said so, and done again."""
    problem = files.manifest_problem(directory)
    if problem and os.path.exists(directory) and problem != "no " + files.MANIFEST:
        print("sweep: %s in %s cannot be trusted (%s): doing it again" % (what, directory, problem), flush=True)
    return problem is None


def run(sss, out, scene, size, config):
    directory = os.path.join(out, "runs", config_id(config))
    report_path = os.path.join(directory, "report.json")
    if reusable(directory, "the render"):
        report = json.load(open(report_path))
        if "compare" in report:
            return config, report, True
    os.makedirs(directory, exist_ok=True)
    # One reference for every run: it does not depend on any knob (not even the STL), and main()
    # renders it before the runs start, so they only read it.
    target = os.path.abspath(os.path.join(out, "reference", "compare_reference"))
    os.makedirs(target, exist_ok=True)
    shared = os.path.join(directory, "compare_reference")
    if not os.path.exists(shared):
        os.symlink(target, shared)
    command = [sss, "render", "--scene", scene, "--width", str(size), "--height", str(size), "--out", directory,
               "--compare", "reference"] + arguments(config, out)
    done = cluster.run_command(command)
    if done.returncode != 0:
        raise RuntimeError("%s failed: %s" % (" ".join(command), "".join(done.stderr.strip().splitlines()[-1:])))
    return config, json.load(open(report_path)), False


def beauty_flip(directory):
    """Mean FLIP (NVIDIA's perceptual difference, PyPI flip-evaluator) of the run's beauty image
    against the reference's, both as a person sees them (the 8-bit sRGB PNGs)."""
    _, mean, _ = flip_evaluator.evaluate(os.path.join(directory, "compare_reference", "beauty.png"),
                                         os.path.join(directory, "beauty.png"), "LDR")
    return float(mean)


def design_of(config):
    """The hardware a configuration needs: what changes the units (profile, Rd table size,
    mapping, interpolation). STL size and threshold change only how much data flows."""
    design = {"profile": config.get("profile", "default"), "table_size": config.get("table_size", 1024),
              "table_mapping": config.get("table_mapping", "r"), "interpolate": bool(config.get("interpolate"))}
    if "widths" in config:
        design["widths"] = config["widths"]
    return design


def synthesise(sss, out, design, scene):
    """The HLS flow without co-simulation or place and route, cached by the design's key; returns
    the design's HLS report and its pipeline schema."""
    directory = os.path.join(out, "designs", config_id(design))
    report_path, schema_path = os.path.join(directory, "hls_report.json"), os.path.join(directory, "pipeline.json")
    if not reusable(directory, "the design"):
        command = [sss, "hls", "--scene", scene, "--no-ecp5", "--no-cosim", "--vectors", "20", "--width", "32", "--height", "32",
                   "--out", directory, "--profile",
                   width_profile(out, design["widths"]) if "widths" in design else design["profile"], "--table-size", str(design["table_size"]),
                   "--table-mapping", design["table_mapping"]] + (["--interpolate"] if design["interpolate"] else [])
        done = cluster.run_command(command)
        if done.returncode != 0:
            raise RuntimeError("%s failed: %s" % (" ".join(command), "".join(done.stderr.strip().splitlines()[-1:])))
    return json.load(open(report_path)), schema.load(schema_path)


# Lane counts of the lanes knob: the default design's error with each count's resources and rate.
LANES = (1, 2, 4, 8, 16, 32)


def frame_rate(report, pipeline, row, lanes):
    """Cycles of the row's frame through sss_top (the flow's cycle model, with the design's unit
    latencies) and frames per second at the design's XLS-scheduled clock: the slowest unit's
    critical path under the delay model, not a routed FPGA clock (the sweep skips place and route)."""
    units = report["units"]
    latency = {name: u.get("latency_cycles") or u["stages"] + 1 for name, u in units.items()}
    cycles = sum(pipeline.frame_cycles(latency, row["stl_count"], row["asl_count"], row["visible_pixels"], lanes,
                                       report["top"]["parameters"]["slots"]))
    clock_mhz = 1e6 / max(u["critical_path_ps"] or report["clock_ps"] for u in units.values())
    return cycles, clock_mhz, clock_mhz * 1e6 / cycles


def pareto(points):
    """The points no other point beats in both error and time."""
    front = []
    for x, y in sorted(points):
        if not front or y < front[-1][1]:
            front.append((x, y))
    return front


def error_against(rows, cost, label, title, path):
    """The SSS error of every point against one cost, per mode, with the Pareto front."""
    fig, ax = plt.subplots(figsize=(6.4, 4.2))
    for mode, marker in (("float", "o"), ("fixed", "s")):
        pts = [(r[cost], r["sss_rel_rmse"]) for r in rows if r["mode"] == mode]
        if pts:
            ax.scatter(*zip(*pts), marker=marker, label=mode, alpha=0.7)
    ax.plot(*zip(*pareto([(r[cost], r["sss_rel_rmse"]) for r in rows])), color="black", linewidth=1, label="Pareto front")
    ax.set(xscale="log", yscale="log", xlabel=label, ylabel="SSS term relative RMSE", title=title)
    ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)


def bars(rows, key, title, path):
    """The SSS error of the rows that set `key`, one bar each."""
    pts = sorted((str(r[key]), r["sss_rel_rmse"]) for r in rows if key in r)
    if not pts:
        return
    fig, ax = plt.subplots(figsize=(6.4, 4.2))
    ax.bar(range(len(pts)), [e for _, e in pts], color="tab:blue")
    ax.set_xticks(range(len(pts)), [k for k, _ in pts], rotation=30, ha="right", fontsize=8)
    ax.set(yscale="log", ylabel="SSS term relative RMSE vs reference", title=title)
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)


def plot(rows, out):
    table = [r for r in rows if r["mode"] == "float" and "table_size" in r and not r.get("interpolate")]
    fig, ax = plt.subplots(figsize=(6.4, 4.2))
    for mapping, marker in (("r", "o"), ("r2", "s"), ("log_r2", "^")):
        pts = sorted((r["table_size"], r["sss_rel_rmse"]) for r in table if r["table_mapping"] == mapping)
        if pts:
            ax.plot(*zip(*pts), marker=marker, label="mapping " + mapping)
    interp = sorted((r["table_size"], r["sss_rel_rmse"]) for r in rows if r.get("interpolate"))
    if interp:
        ax.plot(*zip(*interp), marker="x", linestyle="--", label="r, interpolated")
    ax.axvline(100, color="grey", linewidth=0.8, linestyle=":")
    ax.text(105, max((r["sss_rel_rmse"] for r in table), default=1.0), "paper: noise below ~100", fontsize=8, va="top")
    ax.set(xscale="log", yscale="log", xlabel="Rd table entries", ylabel="SSS term relative RMSE vs reference",
           title="Error against Rd table size (float mode)")
    ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(os.path.join(out, "error_vs_table_size.png"), dpi=120)
    plt.close(fig)

    # (the sampling strategies' rows also have an STL size: they are another plot)
    stl = sorted((r["stl_size"], r["sss_rel_rmse"]) for r in rows if "stl_size" in r and "sampling" not in r)
    if stl:
        fig, ax = plt.subplots(figsize=(6.4, 4.2))
        ax.plot(*zip(*stl), marker="o")
        ax.set(xscale="log", yscale="log", xlabel="STL capacity", ylabel="SSS term relative RMSE vs reference",
               title="Error against the number of samples (float mode)")
        fig.tight_layout()
        fig.savefig(os.path.join(out, "error_vs_stl_size.png"), dpi=120)
        plt.close(fig)

    bars(rows, "sampling", "STL sampling strategy at 512 entries (float mode)",
         os.path.join(out, "error_vs_sampling.png"))
    error_against(rows, "pass2_ms", "C-simulation pass-2 time (ms)", "Error against C-simulation time",
                  os.path.join(out, "error_vs_time.png"))
    if all("lut" in r for r in rows):
        error_against(rows, "lut", "LUT6 of the whole pipeline (Yosys, xc7, at the row's lanes)",
                      "Error against FPGA resources", os.path.join(out, "error_vs_luts.png"))
        # Cycles per frame: the frame rate is the clock over them. (The sweep skips place and
        # route, and XLS's ASIC delay model says little about an FPGA's clock.)
        error_against(rows, "frame_cycles", "cycles per frame of sss_top (fps = clock / cycles)",
                      "Error against frame rate (lanes: the default design at 1 to %d)" % LANES[-1],
                      os.path.join(out, "error_vs_fps.png"))

    widths = sorted((r["widths"], r) for r in rows if "widths" in r)
    # The default profile at the same lanes as the variants (the lanes knob adds rows of it).
    baseline = [r for r in rows if r.get("profile") == "default" and r["mode"] == "fixed"
                and (not widths or r.get("lanes") == widths[0][1].get("lanes"))]
    if widths and baseline:
        fig, ax = plt.subplots(figsize=(6.4, 4.2))
        labels = [w for w, _ in widths]
        ax.bar(range(len(widths)), [r["sss_rel_rmse"] for _, r in widths], color="tab:blue")
        ax.axhline(baseline[0]["sss_rel_rmse"], color="black", linewidth=1, linestyle="--", label="default profile")
        if all("lut" in r for _, r in widths) and "lut" in baseline[0]:
            for i, (_, r) in enumerate(widths):
                ax.text(i, r["sss_rel_rmse"], "%+d LUT" % (r["lut"] - baseline[0]["lut"]), ha="center", va="bottom",
                        fontsize=7, rotation=90)
        ax.set_xticks(range(len(widths)), labels, rotation=45, ha="right", fontsize=8)
        # A linear axis from zero: bars on a log axis have no base, and the differences between
        # the variants are a small part of the error.
        ax.set_ylim(0.0, 1.35 * max(r["sss_rel_rmse"] for _, r in widths))  # room for the LUT labels
        ax.set(ylabel="SSS term relative RMSE vs reference",
               title="Fraction bits per stage (fixed mode, from the default profile)")
        ax.legend(fontsize=8)
        fig.tight_layout()
        fig.savefig(os.path.join(out, "error_vs_widths.png"), dpi=120)
        plt.close(fig)

    strip = sorted((r["table_size"], r["directory"]) for r in table if r["table_mapping"] == "r")
    if strip:
        images = [mpimg.imread(os.path.join(d, "diff_sss.png"))[..., :3] for _, d in strip]
        fig, axes = plt.subplots(1, len(images), figsize=(1.9 * len(images), 2.3))
        for ax, (size, _), image in zip(np.atleast_1d(axes), strip, images):
            ax.imshow(image)
            ax.set_title("%d entries" % size, fontsize=8)
            ax.axis("off")
        fig.suptitle("|float - reference| of the SSS term (red = 10 % of the peak)", fontsize=9)
        fig.tight_layout()
        fig.savefig(os.path.join(out, "table_size_strip.png"), dpi=120)
        plt.close(fig)


def sweep_scene(args, scene, out):
    """The whole grid on one scene into `out`; returns its rows."""
    size = 128 if args.quick else 256
    # The folders the tasks' own folders go into, made before the tasks run side by side: a task
    # that had to make one itself would race another's removal of it (sss hls and render probe
    # their output folder and remove what they made for the probe).
    for folder in ("runs", "designs"):
        os.makedirs(os.path.join(out, folder), exist_ok=True)
    files.remove_abandoned_partials(out)  # what a killed run was writing
    # The reference once, into the folder every run links to.
    reference = os.path.join(out, "reference")
    if not reusable(os.path.join(reference, "compare_reference"), "the reference"):
        print("sweep: rendering the reference of %s" % scene, flush=True)
        subprocess.run([args.sss, "render", "--scene", scene, "--width", str(size), "--height", str(size),
                        "--out", reference, "--compare", "reference"], check=True, capture_output=True)
    configs = [c for c in configurations(args.quick) if args.only.search(config_id(c))]
    rows = []
    by_key = {"render-" + config_id(c): c for c in configs}
    tasks = [(key, run, (args.sss, out, scene, size, c)) for key, c in by_key.items()]
    for key, result, error in cluster.run_tasks(args.client, tasks, "sweep", lambda r: " (cached)" if r[2] else ""):
        config = by_key[key]
        row = dict(config)
        row.update({"scene": scene, "directory": os.path.join(out, "runs", config_id(config))})
        if error:
            row["failed"] = error
            rows.append(row)
            continue
        report = result[1]
        row.update({"sss_rel_rmse": report["compare"]["sss"]["rel_rmse"],
                    "sss_psnr_db": report["compare"]["sss"]["psnr_db"],
                    "sss_max_abs": report["compare"]["sss"]["max_abs"],
                    "beauty_psnr_db": report["compare"]["beauty"]["psnr_db"],
                    "beauty_rel_rmse": report["compare"]["beauty"]["rel_rmse"],
                    "sss_rel_p50": report["compare"]["sss"]["rel_error"]["p50"],
                    "sss_rel_p99": report["compare"]["sss"]["rel_error"]["p99"],
                    "sss_rel_max": report["compare"]["sss"]["rel_error"]["max"],
                    "beauty_flip": beauty_flip(row["directory"]),
                    "pass2_ms": report["time_ms"]["pass2"], "asl_count": report["asl_count"],
                    "visible_pixels": report["visible_pixels"],
                    "stl_count": report["stl_count"], "saturations": report.get("saturation_total", 0)})
        rows.append(row)
    if args.resources:
        measured = [r for r in rows if "failed" not in r]
        designs = {config_id(design_of(r)): design_of(r) for r in measured}
        print("sweep: synthesising %d designs" % len(designs), flush=True)
        tasks = [("design-" + key, synthesise, (args.sss, out, design, scene)) for key, design in designs.items()]
        resources, design_errors = {}, {}
        for task_key, result, error in cluster.run_tasks(args.client, tasks, "sweep"):
            key = task_key[len("design-"):]
            if error:
                design_errors[key] = error
            else:
                resources[key] = result
        for r in measured:
            key = config_id(design_of(r))
            if key in design_errors:
                r["failed"] = "design %s: %s" % (key, design_errors[key])
                continue
            report, pipeline = resources[key]
            r.update({k: report["top"]["resources_xc7"][k] for k in ("lut", "ff", "dsp", "bram")})
            r["lanes"] = report["lanes"]
            r["frame_cycles"], r["clock_mhz_xls"], r["fps_at_xls_clock"] = frame_rate(report, pipeline, r, report["lanes"])
        # The lanes knob: the default configuration's image (lanes do not change a pixel), with
        # each count's resources and rate (when --only kept that configuration).
        default = next((r for r in rows if r["mode"] == "fixed" and r.get("profile") == "default" and "failed" not in r), None)
        report, pipeline = resources[config_id(design_of(default))] if default else (None, None)
        for lanes in LANES if default else ():
            if lanes == report["lanes"]:
                continue
            row = {k: v for k, v in default.items() if k not in ("lut", "ff", "dsp", "bram")}
            usage = flow_report.pipeline_resources(pipeline, report["units"], report["top"], "XC7K325T", lanes)
            row.update({"lanes": lanes, "lut": usage["lut"], "ff": usage["ff"], "dsp": usage["mult"], "bram": usage["bram"]})
            row["frame_cycles"], row["clock_mhz_xls"], row["fps_at_xls_clock"] = frame_rate(report, pipeline, row, lanes)
            rows.append(row)
    rows.sort(key=lambda r: config_id({k: r[k] for k in r if k in ("mode", "table_size", "table_mapping", "interpolate",
                                                                     "stl_size", "sampling", "threshold", "profile", "widths",
                                                                     "lanes")}))
    write_results(rows, out, {"scene": scene, "size": size, "provenance": json.loads(args.provenance)})
    measured = [r for r in rows if "failed" not in r]
    if measured:
        plot(measured, out)
    return rows


KEYS = ["scene", "mode", "table_size", "table_mapping", "interpolate", "stl_size", "sampling", "threshold", "profile",
        "widths", "lanes", "sss_rel_rmse", "sss_psnr_db", "sss_max_abs", "sss_rel_p50", "sss_rel_p99", "sss_rel_max",
        "beauty_psnr_db", "beauty_rel_rmse", "beauty_flip", "pass2_ms",
        "asl_count", "stl_count", "visible_pixels", "saturations", "lut", "ff", "dsp", "bram", "frame_cycles",
        "clock_mhz_xls", "fps_at_xls_clock", "failed"]


def write_results(rows, out, header):
    files.write_json(os.path.join(out, "results.json"), dict(header, results=rows))
    table = io.StringIO(newline="")
    writer = csv.DictWriter(table, fieldnames=KEYS, extrasaction="ignore")
    writer.writeheader()
    writer.writerows(rows)
    files.write_text(os.path.join(out, "results.csv"), table.getvalue())


def refuse(message):
    """Bad input: the message and exit status 2, as sss gives (README "Exit status")."""
    print("sweep: " + message, file=sys.stderr)
    sys.exit(2)


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("sss")
    parser.add_argument("out")
    parser.add_argument("--quick", action="store_true")
    parser.add_argument("--scene", default="default", help="a scene, or several separated by commas")
    parser.add_argument("--jobs", type=int, default=os.cpu_count() or 2, help="worker processes of the local cluster")
    parser.add_argument("--scheduler", metavar="ADDRESS", help="a running Dask scheduler (tcp://host:8786) instead")
    parser.add_argument("--resources", action="store_true",
                        help="also synthesise every distinct design (xc7 LUT/FF/DSP/BRAM of the whole pipeline; cached)")
    parser.add_argument("--only", default="", metavar="REGEX",
                        help="only the configurations whose name (the runs/ folder's) matches REGEX")
    parser.add_argument("--provenance", default="{}", help="JSON: the sss version, commit and command line (from sss sweep)")
    args = parser.parse_args()
    try:
        args.only = re.compile(args.only)
    except re.error as error:
        refuse("--only '%s': not a regular expression (%s)" % (args.only, error))
    if args.jobs < 1:
        refuse("--jobs %d: must be at least 1" % args.jobs)
    if not any(args.only.search(config_id(c)) for c in configurations(args.quick)):
        refuse("--only '%s' matches no configuration (they are named like %s)"
               % (args.only.pattern, config_id(configurations(True)[0])))
    scenes = [s for s in args.scene.split(",") if s]
    args.client = cluster.connect(args.scheduler, args.jobs, "sweep")
    try:
        if len(scenes) == 1:
            rows = sweep_scene(args, scenes[0], args.out)
        else:  # one folder per scene, and every row in one table
            rows = []
            for scene in scenes:
                rows += sweep_scene(args, scene, os.path.join(args.out, os.path.splitext(os.path.basename(scene))[0]))
            os.makedirs(args.out, exist_ok=True)
            write_results(rows, args.out, {"scenes": scenes})
    finally:
        cluster.close(args.client)
    print("sweep: wrote %s/results.csv, results.json and the plots" % args.out)
    failed = [r for r in rows if "failed" in r]
    if failed:
        print("sweep: %d of %d configurations failed (results.csv, column 'failed'), e.g. %s"
              % (len(failed), len(rows), failed[0]["failed"]), file=sys.stderr)
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
