#include "host/cli/cli.h"
#include "host/support/errors.h"
#include "host/support/provenance.h"
#include "host/support/files.h"
#include "host/support/install_paths.h"
#include "host/cli/bench_anchors.h"
#include "host/cli/bench_table1.h"
#include "host/cli/commands.h"
#include "host/support/metrics.h"
#include "host/accel/profile.h"
#include "host/render/render.h"
#include "host/cli/scene_options.h"

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <iostream>

namespace sss {
namespace {

const std::vector<OptionSpec>& bench_options() {
  static const std::vector<OptionSpec> specs = {
      {"mesh", "FILE", "also run data/scenes/bunny.json with this mesh (e.g. the Stanford bunny)"},
      {"width", "N", "image width (default 512)"},
      {"height", "N", "image height (default 512)"},
      {"profiles", "A,B,..", "precision profiles for fixed mode (default: default,wide)"},
      {"out", "DIR", "where bench.json and bench.md go (default out/bench)"},
      {"table1", "", "only the paper's Table 1 in its layout, for the bunny (--mesh, default: data/scenes/bunny.json's)"},
      {"more-meshes", "FILE,..", "with --table1: a further row for each mesh, fitted into the bunny's box"},
      {"clock-mhz", "F", "with --table1: the hardware model's clock (default 81.5, the routed top of docs/realtime.md)"},
      {"help", "", "this text"},
  };
  return specs;
}

std::vector<std::string> split(const std::string& text, char separator) {
  std::vector<std::string> parts;
  std::size_t start = 0;
  for (std::size_t end; (end = text.find(separator, start)) != std::string::npos; start = end + 1)
    parts.push_back(text.substr(start, end - start));
  parts.push_back(text.substr(start));
  return parts;
}

std::string psnr_text(const ImageError& e) {
  char text[32];
  std::snprintf(text, sizeof text, std::isfinite(e.psnr_db) ? "%.2f" : "inf", e.psnr_db);
  return text;
}

// `sss bench --table1`: writes OUT/table1.json and OUT/table1.md and prints the table.
int table1_command(const CommandLine& cli, const std::string& out) {
  Table1Options options;
  options.width = cli.get_int("width", 512), options.height = cli.get_int("height", 512);
  options.clock_mhz = cli.get_double("clock-mhz", 81.5);
  if (!(options.clock_mhz > 0.0)) throw InputError("--clock-mhz " + *cli.get("clock-mhz") + ": must be > 0");
  options.profile = split(cli.get("profiles").value_or("default"), ',').front();
  const std::string bunny_scene = data_dir() + "/scenes/bunny.json";
  options.bunny_mesh = cli.get("mesh").value_or(load_scene(bunny_scene).mesh_path);
  if (!std::filesystem::exists(options.bunny_mesh))
    throw InputError("--table1 needs the Stanford bunny: " + options.bunny_mesh +
                     (cli.has("mesh") ? " does not exist" : " (the mesh of " + bunny_scene + ") does not exist; give --mesh FILE"));
  if (const auto more = cli.get("more-meshes"))
    for (const std::string& mesh : split(*more, ',')) {
      if (!std::filesystem::exists(mesh)) throw InputError("--more-meshes: " + mesh + ": no such mesh file");
      options.more_meshes.push_back(mesh);
    }
  const Table1 table = run_table1(options);
  std::filesystem::create_directories(out);
  write_text_file(out + "/table1.json", nlohmann::json{{"provenance", provenance()}, {"table1", table.json}}.dump(2) + "\n");
  write_text_file(out + "/table1.md", table.markdown);
  std::fputs(table.markdown.c_str(), stdout);
  std::printf("wrote %s/table1.json and %s/table1.md\n", out.c_str(), out.c_str());
  return 0;
}

}  // namespace

int bench_command(const std::vector<std::string>& args) {
  const CommandLine cli(args, bench_options());
  if (cli.has("help")) {
    std::cout << usage("bench",
                       "Renders each benchmark scene in every mode (reference, float-analytic, float, and fixed\n"
                       "with each profile) on the same inputs, one after the other in one run, and prints the\n"
                       "pass-2 times, their ratios and the errors.",
                       bench_options());
    return 0;
  }
  if (!cli.has("table1"))
    for (const char* option : {"more-meshes", "clock-mhz"})
      if (cli.has(option)) throw InputError(std::string("--") + option + " belongs to --table1, which was not given");
  const std::string out = cli.get("out").value_or("out/bench");
  prepare_output_directory(out);
  if (cli.has("table1")) return table1_command(cli, out);
  const std::string width = std::to_string(cli.get_int("width", 512)), height = std::to_string(cli.get_int("height", 512));
  std::vector<std::unique_ptr<Profile>> profiles;
  for (const std::string& name : split(cli.get("profiles").value_or("default,wide"), ','))
    profiles.push_back(load_profile(name));
  std::vector<std::vector<std::string>> runs = {{"--scene", "default", "--width", width, "--height", height}};
  if (const auto mesh = cli.get("mesh")) {
    if (!std::filesystem::exists(*mesh)) throw InputError(*mesh + ": no such mesh file");
    runs.push_back({"--scene", data_dir() + "/scenes/bunny.json", "--mesh", *mesh, "--width", width,
                    "--height", height});
  }

  nlohmann::json results = nlohmann::json::array();
  std::string speed =
      "| scene | vertices | visible px | STL | ASL | reference | float-analytic | float | table speed-up | "
      "float total | float pass 1: STL / Rd table / per frame |";
  std::string accuracy = "| scene | mode | SSS PSNR dB vs float | SSS rel. RMSE vs reference | SSS per-pixel p99 vs reference | "
                         "SSS PSNR dB vs reference | beauty PSNR dB vs reference | saturations |\n"
                         "|---|---|---|---|---|---|---|---|\n";
  std::string anchor_table = "| scene | pass 2 | time (best of 3) | M pairs/s | speed vs SoA loop | float mode's bits |\n"
                             "|---|---|---|---|---|---|\n";
  for (const auto& profile : profiles) speed += " fixed (" + profile->name + ") | fixed/float |";
  speed += "\n|---|---|---|---|---|---|---|---|---|---|---|";
  for (std::size_t i = 0; i < profiles.size(); ++i) speed += "---|---|";
  speed += "\n";

  for (const auto& run : runs) {
    const Scene scene = scene_from_options(CommandLine(run, with_scene_options({{"help", "", ""}})));
    std::fprintf(stderr, "bench: %s at %dx%d\n", scene.name.c_str(), scene.camera.width, scene.camera.height);
    const PreparedFrame inputs = prepare_frame(scene);
    // The modes on the same inputs, one after the other, so the ratios see the same machine load.
    const RenderedFrame reference = render_frame(inputs, Mode::Reference);
    const RenderedFrame analytic = render_frame(inputs, Mode::FloatAnalytic);
    const RenderedFrame floating = render_frame(inputs, Mode::Float);
    const double float_ms = floating.sss.pass2_ms;
    char line[512];
    std::snprintf(line, sizeof line, "| %s | %zu | %zu | %d | %d | %.0f ms | %.0f ms | %.0f ms | %.1fx | %.0f ms | %.0f / %.0f / %.1f ms |",
                  scene.name.c_str(), inputs.mesh.positions.size(), inputs.pixels.size(), floating.sss.stl_count,
                  floating.sss.asl_count, reference.sss.pass2_ms, analytic.sss.pass2_ms, float_ms,
                  analytic.sss.pass2_ms / std::max(float_ms, 1e-9), frame_report(inputs, floating)["time_ms"]["total"].get<double>(),
                  floating.sss.stl_ms, floating.sss.rd_table_ms, floating.sss.pass1_per_frame_ms);
    std::string row = line;
    nlohmann::json result = {{"scene", scene.name},
                             {"reference", frame_report(inputs, reference)},
                             {"float_analytic", frame_report(inputs, analytic)},
                             {"float", frame_report(inputs, floating)},
                             {"table_speedup_pass2", analytic.sss.pass2_ms / std::max(float_ms, 1e-9)},
                             {"fixed", nlohmann::json::array()}};
    auto accuracy_row = [&](const std::string& mode, const RenderedFrame& frame, const std::string& saturations) {
      const ImageError vs_float = image_error(frame.subsurface, floating.subsurface);
      const ImageError sss = image_error(frame.subsurface, reference.subsurface);
      const ImageError beauty = image_error(frame.beauty, reference.beauty);
      std::snprintf(line, sizeof line, "| %s | %s | %s | %.4f | %.2f %% | %s | %s | %s |\n", scene.name.c_str(),
                    mode.c_str(), mode == "float" ? "-" : psnr_text(vs_float).c_str(), sss.rel_rmse, 100.0 * sss.rel_p99,
                    psnr_text(sss).c_str(), psnr_text(beauty).c_str(), saturations.c_str());
      accuracy += line;
      return nlohmann::json{{"vs_float", {{"sss", to_json(vs_float)}}},
                            {"vs_reference", {{"sss", to_json(sss)}, {"beauty", to_json(beauty)}}}};
    };
    // Float pass 2 against plain loops doing the same work on the same threads (host/cli/bench_anchors.h).
    const AlgorithmParams& a = scene.algorithm;
    if (a.table_mapping == hls::TableMapping::Radius && !a.table_interpolation) {
      const nlohmann::json anchors = measure_pass2_anchors(inputs, 3);
      result["pass2_anchors"] = anchors;
      auto anchor_row = [&](const char* label, const char* key) {
        const nlohmann::json& x = anchors[key];
        std::snprintf(line, sizeof line, "| %s | %s | %.1f ms | %.0f | %.2fx | %s |\n", scene.name.c_str(), label,
                      x["ms"].get<double>(), x["mpairs_per_s"].get<double>(),
                      anchors["soa_loop"]["ms"].get<double>() / x["ms"].get<double>(), x["float_bits"].get<bool>() ? "yes" : "no");
        anchor_table += line;
      };
      anchor_row("float (kernel, SIMD)", "float_simd_kernel");
      anchor_row("float (kernel, a pixel at a time)", "float_scalar_kernel");
      anchor_row("plain scalar loop", "scalar_loop");
      anchor_row("plain SoA loop (auto-vectorised)", "soa_loop");
    }
    result["float"]["accuracy"] = accuracy_row("float", floating, "-");
    result["float_analytic"]["accuracy"] = accuracy_row("float-analytic", analytic, "-");
    for (const auto& profile : profiles) {
      const RenderedFrame fixed = render_frame(inputs, Mode::Fixed, profile.get());
      std::snprintf(line, sizeof line, " %.0f ms | %.1fx |", fixed.sss.pass2_ms, fixed.sss.pass2_ms / std::max(float_ms, 1e-9));
      row += line;
      nlohmann::json report = frame_report(inputs, fixed, profile.get());
      report["accuracy"] = accuracy_row("fixed (" + profile->name + ")", fixed, std::to_string(profile->total_saturations()));
      report["pass2_ratio_to_float"] = fixed.sss.pass2_ms / std::max(float_ms, 1e-9);
      result["fixed"].push_back(report);
    }
    speed += row + "\n";
    results.push_back(result);
  }

  std::filesystem::create_directories(out);
  write_text_file(out + "/bench.json", nlohmann::json{{"provenance", provenance()}, {"runs", results}}.dump(2) + "\n");
  const std::string anchors_heading =
      "\n## Float pass 2 against plain loops (the same pixels, entries and table words, the same threads)\n\n";
  const std::string markdown =
      "# sss bench\n\nAll modes on the same inputs, one after the other in one run. Pass-2 times (the accumulator); "
      "reference = double, analytic Rd, the surface integral converged independently of the samples; "
      "float-analytic = the paper's algorithm in float with Rd "
      "evaluated directly; float = the same with the Rd table (table speed-up = float-analytic / float, the paper's "
      "Table 1 reports about 12x); fixed = the bit-accurate kernels with a precision profile.\n\n## Time (pass 2)\n\n" +
      speed + anchors_heading + anchor_table + "\n## Accuracy\n\n" + accuracy;
  write_text_file(out + "/bench.md", markdown);
  std::fputs(("## Time (pass 2)\n\n" + speed + anchors_heading + anchor_table + "\n## Accuracy\n\n" + accuracy).c_str(), stdout);
  std::printf("wrote %s/bench.json and %s/bench.md\n", out.c_str(), out.c_str());
  return 0;
}

}  // namespace sss
