#include "host/cli/cli.h"
#include "host/support/files.h"
#include "host/cli/commands.h"
#include "host/flow/hls_flow.h"
#include "host/accel/kernel_pipeline.h"
#include "host/render/output_points.h"
#include "host/render/render.h"
#include "host/cli/scene_options.h"
#include "host/support/errors.h"

#include <cmath>
#include <filesystem>
#include <iostream>

namespace sss {
namespace {

const std::vector<OptionSpec>& hls_options() {
  static const std::vector<OptionSpec> specs = with_scene_options({
      {"profile", "NAME|FILE", "precision profile (default: default)"},
      {"clock-ps", "N", "clock target in picoseconds for XLS scheduling (default 4000)"},
      {"delay-model", "NAME", "XLS delay model: asap7 (default), sky130, unit"},
      {"vectors", "N", "random test vectors per kernel, besides the frame's own (default 2000)"},
      {"lanes", "L", "accumulator lanes of the frame-time model (default: the profile's)"},
      {"multiplier-width", "N", "products wider than N bits become partial products of N bits (default 18, the ECP5's; 0: off)"},
      {"no-ecp5", "", "skip ECP5 synthesis and place-and-route (no fmax, no frame model)"},
      {"no-cosim", "", "skip the Verilator co-simulation (resources only, as the sweep uses it)"},
      {"route-top", "", "also synthesise, place and route the whole top at --lanes on the LFE5U-85F (slow; its fmax clocks the frame model)"},
      {"route-seeds", "N", "with --route-top: place and route the top with nextpnr seeds 1..N (two at a time on two cores) and keep the fastest (default 1)"},
      {"route-timeout", "S", "with --route-top: stop a seed's place and route after S seconds and count it as not routed (default: none)"},
      {"cosim-width", "N", "width of the frame the whole pipeline is co-simulated on (default 64; height by the aspect)"},
      {"trace", "UNIT|top", "dump that unit's co-simulation, or the whole top's (sss_top), as FST waveforms into DIR/cosim/<name>/ (a run with a mismatch always gets a window around its first one)"},
      {"axi-stream", "", "also co-simulate the frame through the AXI4-Stream wrapper sss_top_axis (always generated and linted)"},
      {"out", "DIR", "output folder (default out/hls)"},
      {"help", "", "this text"},
  });
  return specs;
}

}  // namespace

int hls_command(const std::vector<std::string>& args, const std::string& command) {
  const CommandLine cli(args, hls_options());
  if (cli.has("help")) {
    std::cout << usage(command,
                       "Records every kernel's datapath from its C++ source (hls::Traced), lowers it to XLS IR,\n"
                       "checks the IR against the C-simulation on test vectors, then schedules and generates\n"
                       "pipelined Verilog with ready/valid streams, lints it with Verilator, synthesises it with\n"
                       "Yosys and co-simulates it with Verilator against the C-simulation (the same flow runs\n"
                       "as 'sss cosim'). Then chains the units into the whole pipeline (sss_top: ASL RAM,\n"
                       "interleaved accumulator lanes), lints and synthesises it, and co-simulates a small\n"
                       "frame of the scene through it against 'render --mode fixed'. Writes DIR/ir, DIR/vectors,\n"
                       "DIR/verilog (with the AXI4-Stream wrapper sss_top_axis.v), DIR/cosim, DIR/yosys,\n"
                       "DIR/sss_top.core (FuseSoC), DIR/hls_report.json, DIR/hls_report.md and DIR/cosim_report.json.",
                       hls_options());
    return 0;
  }
  const std::string out = cli.get("out").value_or("out/hls");
  const int clock_ps = cli.get_int("clock-ps", 4000);
  if (clock_ps < 100 || clock_ps > 1000000) throw InputError("--clock-ps " + std::to_string(clock_ps) + ": expected 100 to 1000000");
  const int vectors = cli.get_int("vectors", 2000);
  if (vectors < 0) throw InputError("--vectors must be >= 0");
  const std::string delay_model = cli.get("delay-model").value_or("asap7");
  if (delay_model != "asap7" && delay_model != "sky130" && delay_model != "unit")
    throw InputError("--delay-model '" + delay_model + "': expected asap7, sky130 or unit");
  const int multiplier_width = cli.get_int("multiplier-width", 18);
  if (multiplier_width != 0 && (multiplier_width < 6 || multiplier_width > 64))
    throw InputError("--multiplier-width " + std::to_string(multiplier_width) + ": expected 0 or 6 to 64");
  if (cli.has("route-top") && cli.has("no-ecp5")) throw InputError("--route-top needs the ECP5 flow: drop --no-ecp5");
  for (const char* option : {"route-seeds", "route-timeout"})
    if (cli.has(option) && !cli.has("route-top")) throw InputError(std::string("--") + option + " places the whole top: add --route-top");
  const int route_seeds = cli.get_int("route-seeds", 1);
  if (route_seeds < 1 || route_seeds > 64) throw InputError("--route-seeds " + std::to_string(route_seeds) + ": expected 1 to 64");
  const int route_timeout_s = cli.get_int("route-timeout", 0);
  if (cli.has("route-timeout") && (route_timeout_s < 1 || route_timeout_s > 7 * 24 * 3600))
    throw InputError("--route-timeout " + std::to_string(route_timeout_s) + ": expected 1 to 604800 seconds");
  const Scene scene = scene_from_options(cli);
  const auto profile = load_profile(cli.get("profile").value_or("default"));
  check_scene_fits(scene, *profile);
  const int lanes = cli.get_int("lanes", profile->lanes);
  if (lanes < 1 || lanes > 4096) throw InputError("--lanes " + std::to_string(lanes) + ": expected 1 to 4096");
  const std::string trace = cli.get("trace").value_or("");
  if (!trace.empty()) {
    if (cli.has("no-cosim")) throw InputError("--trace needs the co-simulation: drop --no-cosim");
    std::string names = "top";
    bool known = trace == "top";
    for (const auto& unit : describe_pipeline(scene, *profile).units) {
      names += ", " + unit.name;
      known = known || trace == unit.name;
    }
    if (!known) throw InputError("--trace '" + trace + "': expected one of " + names);
  }
  if (cli.has("axi-stream") && cli.has("no-cosim")) throw InputError("--axi-stream co-simulates the wrapper: drop --no-cosim");
  prepare_output_directory(out);

  // The whole pipeline is co-simulated on a small frame of the same scene (its streams dumped by
  // fixed mode; not needed without co-simulation).
  const int cosim_width = cli.get_int("cosim-width", 64);
  if (cosim_width < 1 || cosim_width > 4096) throw InputError("--cosim-width " + std::to_string(cosim_width) + ": expected 1 to 4096");
  Scene small = scene;
  small.camera.width = cosim_width;
  small.camera.height = std::max(1, static_cast<int>(std::lround(double(scene.camera.height) * cosim_width / scene.camera.width)));
  nlohmann::json top_frame = {{"width", small.camera.width}, {"height", small.camera.height}};
  if (!cli.has("no-cosim")) {
    const PreparedFrame small_inputs = prepare_frame(small);
    std::filesystem::create_directories(out);
    const RenderedFrame small_frame = render_frame(small_inputs, Mode::Fixed, profile.get(), hls_frame_vectors_dir(out));
    top_frame.update({{"visible_pixels", small_frame.output_points["evaluated"]}, {"fixed_ms", small_frame.total_ms}});
  }

  const PreparedFrame inputs = prepare_frame(scene);
  hls::pipeline::FrameCounts counts = fixed_point_frame_counts(inputs, profile->formats);
  if (scene.algorithm.output_stride > 1)  // what pass 2 evaluates
    counts.pixels = static_cast<long>(choose_output_points(inputs).evaluated.size());
  const RenderedFrame floating = render_frame(inputs, Mode::Float);  // the C-simulation's time, beside the model
  HlsFlowSettings settings;
  settings.clock_ps = clock_ps;
  settings.delay_model = delay_model;
  settings.vectors = vectors;
  settings.lanes = lanes;
  settings.multiplier_width = multiplier_width;
  settings.ecp5 = !cli.has("no-ecp5");
  settings.cosim = !cli.has("no-cosim");
  settings.route_top = cli.has("route-top");
  settings.route_seeds = route_seeds;
  settings.route_timeout_s = route_timeout_s;
  settings.trace = trace;
  settings.axi_stream = cli.has("axi-stream");
  const nlohmann::json frame_info = {{"scene", scene.name}, {"width", scene.camera.width}, {"height", scene.camera.height},
                                     {"lights", scene.lights.size()}, {"visible_pixels", counts.pixels},
                                     {"stl_count", counts.stl}, {"asl_count", counts.asl},
                                     {"csim_float_ms", floating.total_ms}};
  run_hls_flow(out, inputs, *profile, settings, frame_info, top_frame);
  return 0;
}

}  // namespace sss
