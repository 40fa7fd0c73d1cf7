#include "host/cli.h"
#include "host/commands.h"
#include "host/kernel_designs.h"
#include "host/render.h"
#include "host/scene_options.h"

#include "hls/xls_ir.h"

#include <cstdio>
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
      {"no-ecp5", "", "skip ECP5 synthesis and place-and-route (no fmax, no frame model)"},
      {"no-cosim", "", "skip the Verilator co-simulation (resources only, as the sweep uses it)"},
      {"out", "DIR", "output folder (default out/hls)"},
      {"help", "", "this text"},
  });
  return specs;
}

}  // namespace

int hls_command(const std::vector<std::string>& args) {
  const CommandLine cli(args, hls_options());
  if (cli.has("help")) {
    std::cout << usage("hls",
                       "Records every kernel's datapath from its C++ source (hls::Traced), lowers it to XLS IR,\n"
                       "checks the IR against the C-simulation on test vectors, then schedules and generates\n"
                       "pipelined Verilog with ready/valid streams, lints it with Verilator, synthesises it with\n"
                       "Yosys and co-simulates it with Verilator against the C-simulation (the same flow runs\n"
                       "as 'sss cosim'). Writes DIR/ir, DIR/vectors, DIR/verilog, DIR/cosim, DIR/yosys,\n"
                       "DIR/hls_report.json, DIR/hls_report.md and DIR/cosim_report.json.",
                       hls_options());
    return 0;
  }
  const std::string out = cli.get("out").value_or("out/hls");
  const int clock_ps = cli.get_int("clock-ps", 4000);
  if (clock_ps < 100 || clock_ps > 1000000) throw std::runtime_error("--clock-ps " + std::to_string(clock_ps) + ": expected 100 to 1000000");
  const int vectors = cli.get_int("vectors", 2000);
  if (vectors < 0) throw std::runtime_error("--vectors must be >= 0");
  const std::string delay_model = cli.get("delay-model").value_or("asap7");
  if (delay_model != "asap7" && delay_model != "sky130" && delay_model != "unit")
    throw std::runtime_error("--delay-model '" + delay_model + "': expected asap7, sky130 or unit");
  const Scene scene = scene_from_options(cli);
  const auto profile = load_profile(cli.get("profile").value_or("default"));
  check_scene_fits(scene, *profile);
  const int lanes = cli.get_int("lanes", profile->lanes);
  if (lanes < 1 || lanes > 4096) throw std::runtime_error("--lanes " + std::to_string(lanes) + ": expected 1 to 4096");

  std::fprintf(stderr, "hls: recording the kernels for scene '%s' with profile '%s'\n", scene.name.c_str(), profile->name.c_str());
  const FrameInputs inputs = prepare_frame(scene);
  const std::vector<KernelDesign> designs = trace_kernels(inputs, *profile, vectors, 1);
  const FrameWork work = fixed_point_frame_work(inputs, *profile);
  const Frame floating = render_frame(inputs, Mode::Float);  // the C-simulation's time, beside the model
  std::filesystem::create_directories(out + "/ir");
  std::filesystem::create_directories(out + "/vectors");
  nlohmann::json manifest = {{"scene", scene.name}, {"profile", profile->name}, {"clock_ps", clock_ps},
                             {"delay_model", delay_model}, {"lanes", lanes}, {"ecp5", !cli.has("no-ecp5")}, {"cosim", !cli.has("no-cosim")},
                             {"frame", {{"scene", scene.name}, {"width", scene.camera.width}, {"height", scene.camera.height},
                                        {"lights", scene.lights.size()}, {"visible_pixels", work.visible_pixels},
                                        {"stl_count", work.stl_count}, {"asl_count", work.asl_count},
                                        {"csim_float_ms", floating.total_ms}}},
                             {"kernels", nlohmann::json::array()}};
  for (const KernelDesign& design : designs) {
    write_text_file(out + "/ir/" + design.name + ".ir", hls::emit_xls_stream(design.graph, design.name, design.name));
    write_text_file(out + "/vectors/" + design.name + ".json", design.vectors_json().dump() + "\n");
    manifest["kernels"].push_back({{"name", design.name}, {"description", design.description},
                                   {"trace_nodes", design.graph.nodes.size()}, {"vectors", design.vectors.size()}});
  }
  write_text_file(out + "/flow.json", manifest.dump(2) + "\n");

  run_project_script("xls_flow.py", {out});
  return 0;
}

}  // namespace sss
