#!/usr/bin/env python3
"""The real-time benchmark (docs/realtime.md): the bunny at 512x512 and 1920x1080, one light and
three, on one LFE5U-85F.

For each light count and each lane count of --lanes, the whole top is synthesised, placed and
routed (`sss hls --route-top`, slow: tens of minutes at 12 lanes) unless DIR/hls_<lights>_l<lanes>
already holds its report; a lane count whose top routes with none of the seeds is listed as not
routed. --lanes auto takes the most lanes whose resources fit the part (the frame model's
best_within_one_device, from a flow run without the top's route) and the two below it. Then, for
each resolution and output stride, the frame is rendered in fixed mode against the converged
reference (`sss render --compare reference`; its bits are the same for any lanes), and each routed
lane count's frame cycles come from the pipeline schema's cycle model with the co-simulated unit
latencies, at that design's routed clock: the row takes the lane count with the most frames a
second. Writes DIR/realtime.json and DIR/realtime.md.

Usage: realtime.py SSS BUNNY_SCENE DIR [--lanes L|L,L..|auto] [--route-seeds N] [--route-timeout S] [--clock-ps P]
                   [--table-mapping M] [--profile P] [--strides S,S..] [--lights N,N..] [--resolutions WxH,WxH..]
"""
import argparse
import json
import os
import subprocess
import sys

from flow import files, schema, synthesis


def run(command, tolerated=None):
    """Runs `command`; exits on failure, unless its output contains `tolerated`: then returns
    the end of that output."""
    print("realtime: " + " ".join(command), flush=True)
    done = subprocess.run(command, capture_output=True, text=True)
    if done.returncode != 0:
        output = (done.stderr or done.stdout).strip()
        if tolerated and tolerated in done.stderr + done.stdout:
            return output[-2000:]
        sys.exit("realtime: %s failed: %s" % (" ".join(command), output[-2000:]))
    return None


def hls_command(args, lights, lanes, directory, route):
    return ([args.sss, "hls", "--scene", args.scene, "--lights", str(lights), "--lanes", str(lanes), "--clock-ps",
             str(args.clock_ps), "--table-mapping", args.table_mapping, "--profile", args.profile, "--vectors", "200",
             "--cosim-width", "32", "--out", directory]
            + (["--route-top", "--route-seeds", str(args.route_seeds)] if route else [])
            + (["--route-timeout", str(args.route_timeout)] if route and args.route_timeout else []))


def lane_candidates(args, lights):
    """The lane counts to route: --lanes, or with auto the part's resource bound and two below."""
    if args.lanes != "auto":
        return [int(l) for l in args.lanes.split(",")]
    directory = os.path.join(args.out, "hls_%d_resources" % lights)
    if not os.path.exists(os.path.join(directory, "hls_report.json")):
        run(hls_command(args, lights, 1, directory, route=False))
    bound = json.load(open(os.path.join(directory, "hls_report.json")))["frame_model"]["best_within_one_device"].get("LFE5U-85F")
    if not bound:
        sys.exit("realtime: not even one lane of %d light(s) fits the LFE5U-85F (%s)" % (lights, directory))
    return [l for l in (bound["lanes"], bound["lanes"] - 1, bound["lanes"] - 2) if l >= 1]


def routed_design(args, lights, lanes):
    """The flow's report and pipeline schema of the top routed at `lanes`, or None (and why) when
    nextpnr routed it with none of the seeds."""
    directory = os.path.join(args.out, "hls_%d_l%d" % (lights, lanes))
    failure = os.path.join(directory, "not_routed.txt")
    if os.path.exists(failure):
        return None, open(failure).read()
    if not os.path.exists(os.path.join(directory, "hls_report.json")):
        why = run(hls_command(args, lights, lanes, directory, route=True), tolerated=synthesis.NOT_ROUTED)
        if why:
            files.write_text(failure, why)
            return None, why
    return (json.load(open(os.path.join(directory, "hls_report.json"))), schema.load(os.path.join(directory, "pipeline.json"))), None


def frame(args, lights, width, height, stride):
    directory = os.path.join(args.out, "render_%d_%dx%d_s%d" % (lights, width, height, stride))
    if not os.path.exists(os.path.join(directory, "report.json")):
        # One reference per light count and resolution (its cache key ignores the stride).
        shared = os.path.abspath(os.path.join(args.out, "reference_%d_%dx%d" % (lights, width, height)))
        os.makedirs(shared, exist_ok=True)
        os.makedirs(directory, exist_ok=True)
        if not os.path.exists(os.path.join(directory, "compare_reference")):
            os.symlink(shared, os.path.join(directory, "compare_reference"))
        run([args.sss, "render", "--scene", args.scene, "--lights", str(lights), "--width", str(width), "--height",
             str(height), "--mode", "fixed", "--table-mapping", args.table_mapping, "--profile", args.profile, "--sss-stride",
             str(stride), "--compare", "reference", "--out", directory])
    return json.load(open(os.path.join(directory, "report.json")))


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("sss")
    parser.add_argument("scene")
    parser.add_argument("out")
    parser.add_argument("--lanes", default="11", help="lane counts to route, L or L,L.., or auto (the resource bound and two below)")
    parser.add_argument("--route-seeds", type=int, default=1, help="placements of each top (nextpnr seeds 1..N); the fastest kept")
    parser.add_argument("--route-timeout", type=int, default=0, help="seconds after which a seed's route is stopped (0: never)")
    parser.add_argument("--clock-ps", type=int, default=1100)
    parser.add_argument("--table-mapping", default="r", help="the Rd table address of the design and the frames (r, r2, log_r2)")
    parser.add_argument("--profile", default="default", help="the precision profile of the design and the frames (a name or a file)")
    parser.add_argument("--strides", default="1,2,3,4,6")
    parser.add_argument("--lights", default="1,3")
    parser.add_argument("--resolutions", default="512x512,1920x1080")
    args = parser.parse_args()
    try:
        resolutions = [tuple(int(n) for n in r.split("x")) for r in args.resolutions.split(",")]
        if any(len(r) != 2 or min(r) < 1 for r in resolutions):
            raise ValueError
    except ValueError:
        parser.error("--resolutions %s: expected WIDTHxHEIGHT[,WIDTHxHEIGHT..]" % args.resolutions)
    if args.lanes != "auto" and not all(l.isdigit() and int(l) >= 1 for l in args.lanes.split(",")):
        parser.error("--lanes %s: expected L, L,L.. (each at least 1) or auto" % args.lanes)
    if args.route_seeds < 1:
        parser.error("--route-seeds %d: expected at least 1" % args.route_seeds)
    os.makedirs(args.out, exist_ok=True)
    rows, designs = [], []
    for lights in [int(l) for l in args.lights.split(",")]:
        routed_tops = []
        for lanes in lane_candidates(args, lights):
            design, why = routed_design(args, lights, lanes)
            entry = {"lights": lights, "lanes": lanes, "routed": design is not None}
            if design:
                report, pipeline = design
                routed = report["top"]["ecp5_routed"]
                entry.update(clock_mhz=routed["fmax_mhz"], utilisation_percent=routed["utilisation_percent"],
                             seeds=routed.get("seeds"), critical_path=routed["critical_path"])
                routed_tops.append((lanes, routed, pipeline, report))
            else:
                entry["why"] = why
            designs.append(entry)
            print("realtime: %d light(s), %d lanes: %s" % (lights, lanes, "%.1f MHz" % entry["clock_mhz"] if design
                                                             else "not routed"), flush=True)
        if not routed_tops:
            sys.exit("realtime: no lane count of %d light(s) routed: %s" % (lights, [d["lanes"] for d in designs if d["lights"] == lights]))
        for width, height in resolutions:
            for stride in [int(s) for s in args.strides.split(",")]:
                r = frame(args, lights, width, height, stride)
                points = r["output_points"]["evaluated"]
                options = []
                for lanes, routed, pipeline, report in routed_tops:
                    latency = {name: u["latency_cycles"] for name, u in report["units"].items()}
                    slots = report["top"]["parameters"]["slots"]
                    cycles = sum(pipeline.frame_cycles(latency, r["stl_count"], r["asl_count"], points, lanes, slots))
                    options.append({"lanes": lanes, "slots": slots, "clock_mhz": routed["fmax_mhz"], "cycles": cycles,
                                    "fps": round(routed["fmax_mhz"] * 1e6 / cycles, 1), "utilisation_percent": routed["utilisation_percent"]})
                best = max(options, key=lambda o: o["fps"])
                compare = r["compare"]["sss"]
                rows.append(dict(best, profile=args.profile, table_mapping=args.table_mapping, lights=lights, width=width, height=height,
                                 stride=stride, visible_pixels=r["visible_pixels"], evaluated_points=points, stl=r["stl_count"],
                                 asl=r["asl_count"], sss_rel_p99=compare["rel_error"]["p99"], sss_rel_rmse=compare["rel_rmse"],
                                 fps_by_lanes={str(o["lanes"]): o["fps"] for o in options}))
                print("realtime: %d light(s) %dx%d stride %d: %d points, %d lanes, %d cycles, %.1f fps, p99 %.3f, RMSE %.4f"
                      % (lights, width, height, stride, points, best["lanes"], best["cycles"], rows[-1]["fps"], rows[-1]["sss_rel_p99"],
                         rows[-1]["sss_rel_rmse"]), flush=True)
    files.write_json(os.path.join(args.out, "realtime.json"), {"designs": designs, "rows": rows})
    lines = ["Precision profile: %s; Rd table mapping: %s." % (args.profile, args.table_mapping), "",
             "| lights | resolution | stride | points | lanes | routed MHz | LUT4 / FF / MULT18 / DP16KD % | cycles | fps | SSS p99 | SSS rel. RMSE |",
             "|---|---|---|---|---|---|---|---|---|---|---|"]
    for row in rows:
        u = row["utilisation_percent"]
        lines.append("| %d | %dx%d | %d | %d | %d | %.1f | %.0f / %.0f / %.0f / %.0f | %d | %s%.1f%s | %.3f | %.4f |" % (
            row["lights"], row["width"], row["height"], row["stride"], row["evaluated_points"], row["lanes"], row["clock_mhz"],
            u["lut4"], u["ff"], u["mult18x18d"], u["dp16kd"], row["cycles"], "**" if row["fps"] >= 60 else "", row["fps"],
            "**" if row["fps"] >= 60 else "", row["sss_rel_p99"], row["sss_rel_rmse"]))
    lines += ["", "The routed tops (each row above takes the one with the most frames a second):", "",
              "| lights | lanes | routed MHz | LUT4 / FF / MULT18 / DP16KD % | placements |", "|---|---|---|---|---|"]
    for d in designs:
        if d["routed"]:
            u = d["utilisation_percent"]
            seeds = synthesis.placements(d["seeds"] or [])
            lines.append("| %d | %d | %.1f | %.0f / %.0f / %.0f / %.0f | %s |" % (d["lights"], d["lanes"], d["clock_mhz"], u["lut4"], u["ff"],
                                                                             u["mult18x18d"], u["dp16kd"], seeds))
        else:
            lines.append("| %d | %d | not routed | | %s |" % (d["lights"], d["lanes"], d["why"].splitlines()[-1][:200]))
    files.write_text(os.path.join(args.out, "realtime.md"), "\n".join(lines) + "\n")
    print("realtime: wrote %s/realtime.json and realtime.md" % args.out)


if __name__ == "__main__":
    main()
