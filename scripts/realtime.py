#!/usr/bin/env python3
"""The real-time benchmark (docs/realtime.md): the bunny at 512x512 and 1920x1080, one light and
three, on one LFE5U-85F.

For each light count, the whole top at LANES lanes is synthesised, placed and routed
(`sss hls --route-top`, slow: tens of minutes at 11 lanes) unless DIR/hls_<lights> already holds
its report. Then, for each resolution and output stride, the frame is rendered in fixed mode
against the converged reference (`sss render --compare reference`), and the frame's cycles come
from the pipeline schema's cycle model with the co-simulated unit latencies, at the routed clock.
Writes DIR/realtime.json and DIR/realtime.md.

Usage: realtime.py SSS BUNNY_SCENE DIR [--lanes L] [--clock-ps P] [--table-mapping M] [--profile P] [--strides S,S..]
                   [--lights N,N..] [--resolutions WxH,WxH..]
"""
import argparse
import json
import os
import subprocess
import sys

from flow import files, schema



def run(command):
    print("realtime: " + " ".join(command), flush=True)
    done = subprocess.run(command, capture_output=True, text=True)
    if done.returncode != 0:
        sys.exit("realtime: %s failed: %s" % (" ".join(command), (done.stderr or done.stdout).strip()[-2000:]))


def routed_design(args, lights):
    directory = os.path.join(args.out, "hls_%d" % lights)
    if not os.path.exists(os.path.join(directory, "hls_report.json")):
        run([args.sss, "hls", "--scene", args.scene, "--lights", str(lights), "--lanes", str(args.lanes), "--clock-ps",
             str(args.clock_ps), "--table-mapping", args.table_mapping, "--profile", args.profile, "--route-top", "--vectors",
             "200", "--cosim-width", "32", "--out", directory])
    return json.load(open(os.path.join(directory, "hls_report.json"))), schema.load(os.path.join(directory, "pipeline.json"))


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
    parser.add_argument("--lanes", type=int, default=11)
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
    os.makedirs(args.out, exist_ok=True)
    rows = []
    for lights in [int(l) for l in args.lights.split(",")]:
        report, pipeline = routed_design(args, lights)
        routed = report["top"]["ecp5_routed"]
        latency = {name: u["latency_cycles"] for name, u in report["units"].items()}
        slots, lanes = report["top"]["parameters"]["slots"], report["lanes"]
        for width, height in resolutions:
            for stride in [int(s) for s in args.strides.split(",")]:
                r = frame(args, lights, width, height, stride)
                points = r["output_points"]["evaluated"]
                pass1, pass2 = pipeline.frame_cycles(latency, r["stl_count"], r["asl_count"], points, lanes, slots)
                cycles = pass1 + pass2
                compare = r["compare"]["sss"]
                rows.append({"profile": args.profile, "table_mapping": args.table_mapping, "lights": lights, "width": width, "height": height, "stride": stride,
                             "visible_pixels": r["visible_pixels"], "evaluated_points": points, "stl": r["stl_count"],
                             "asl": r["asl_count"], "lanes": lanes, "slots": slots, "clock_mhz": routed["fmax_mhz"],
                             "utilisation_percent": routed["utilisation_percent"], "cycles": cycles,
                             "fps": round(routed["fmax_mhz"] * 1e6 / cycles, 1),
                             "sss_rel_p99": compare["rel_error"]["p99"], "sss_rel_rmse": compare["rel_rmse"]})
                print("realtime: %d light(s) %dx%d stride %d: %d points, %d cycles, %.1f fps, p99 %.3f, RMSE %.4f"
                      % (lights, width, height, stride, points, cycles, rows[-1]["fps"], rows[-1]["sss_rel_p99"],
                         rows[-1]["sss_rel_rmse"]), flush=True)
    files.write_json(os.path.join(args.out, "realtime.json"), rows)
    lines = ["Precision profile: %s; Rd table mapping: %s." % (args.profile, args.table_mapping), "",
             "| lights | resolution | stride | points | lanes | routed MHz | LUT4 / FF / MULT18 / DP16KD % | cycles | fps | SSS p99 | SSS rel. RMSE |",
             "|---|---|---|---|---|---|---|---|---|---|---|"]
    for row in rows:
        u = row["utilisation_percent"]
        lines.append("| %d | %dx%d | %d | %d | %d | %.1f | %.0f / %.0f / %.0f / %.0f | %d | %s%.1f%s | %.3f | %.4f |" % (
            row["lights"], row["width"], row["height"], row["stride"], row["evaluated_points"], row["lanes"], row["clock_mhz"],
            u["lut4"], u["ff"], u["mult18x18d"], u["dp16kd"], row["cycles"], "**" if row["fps"] >= 60 else "", row["fps"],
            "**" if row["fps"] >= 60 else "", row["sss_rel_p99"], row["sss_rel_rmse"]))
    files.write_text(os.path.join(args.out, "realtime.md"), "\n".join(lines) + "\n")
    print("realtime: wrote %s/realtime.json and realtime.md" % args.out)


if __name__ == "__main__":
    main()
