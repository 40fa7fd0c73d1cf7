#include "host/cli.h"
#include "host/commands.h"
#include "host/metrics.h"
#include "host/render.h"
#include "host/scene_options.h"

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
      {"out", "DIR", "where bench.json and bench.md go (default out/bench)"},
      {"help", "", "this text"},
  };
  return specs;
}

struct BenchRow {
  std::string scene;
  nlohmann::json reference, floating, analytic;
  ImageError beauty, sss, table_sss;
};

BenchRow bench_scene(const std::vector<std::string>& scene_args) {
  const std::vector<OptionSpec> specs = with_scene_options({{"help", "", ""}});
  const Scene scene = scene_from_options(CommandLine(scene_args, specs));
  std::fprintf(stderr, "bench: %s at %dx%d\n", scene.name.c_str(), scene.camera.width, scene.camera.height);
  const FrameInputs inputs = prepare_frame(scene);
  // The modes on the same inputs, one after the other, so the ratios see the same machine load.
  const Frame reference = render_frame(inputs, Mode::Reference);
  const Frame floating = render_frame(inputs, Mode::Float);
  const Frame analytic = render_frame(inputs, Mode::FloatAnalytic);
  return {scene.name,
          frame_report(inputs, reference),
          frame_report(inputs, floating),
          frame_report(inputs, analytic),
          image_error(floating.beauty, reference.beauty),
          image_error(floating.subsurface, reference.subsurface),
          image_error(floating.subsurface, analytic.subsurface)};
}

}  // namespace

int bench_command(const std::vector<std::string>& args) {
  const CommandLine cli(args, bench_options());
  if (cli.has("help")) {
    std::cout << usage("bench", "Renders each benchmark scene in reference, float-analytic and float mode on the same\n"
                                "inputs and prints the pass times, the table speed-up and the errors.",
                       bench_options());
    return 0;
  }
  const std::string width = std::to_string(cli.get_int("width", 512)), height = std::to_string(cli.get_int("height", 512));
  std::vector<std::vector<std::string>> runs = {{"--scene", "default", "--width", width, "--height", height}};
  if (const auto mesh = cli.get("mesh")) {
    if (!std::filesystem::exists(*mesh)) throw std::runtime_error(*mesh + ": no such mesh file");
    runs.push_back({"--scene", default_data_dir() + "/scenes/bunny.json", "--mesh", *mesh, "--width", width,
                    "--height", height});
  }
  nlohmann::json results = nlohmann::json::array();
  std::string table =
      "| scene | vertices | visible px | STL | ASL | pass 2 ms: reference | float-analytic | float | table speed-up | "
      "float total ms | SSS rel. RMSE vs reference | SSS PSNR dB | beauty PSNR dB | table alone: SSS PSNR dB |\n"
      "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|\n";
  for (const auto& run : runs) {
    const BenchRow row = bench_scene(run);
    const double ref_ms = row.reference["time_ms"]["pass2"], float_ms = row.floating["time_ms"]["pass2"];
    const double analytic_ms = row.analytic["time_ms"]["pass2"];
    const double speedup = analytic_ms / std::max(float_ms, 1e-9);
    char line[512];
    std::snprintf(line, sizeof line, "| %s | %d | %d | %d | %d | %.1f | %.1f | %.1f | %.1fx | %.1f | %.4f | %.2f | %.2f | %.2f |\n",
                  row.scene.c_str(), row.floating["vertices"].get<int>(), row.floating["visible_pixels"].get<int>(),
                  row.floating["stl_count"].get<int>(), row.floating["asl_count"].get<int>(), ref_ms, analytic_ms,
                  float_ms, speedup, row.floating["time_ms"]["total"].get<double>(), row.sss.rel_rmse, row.sss.psnr_db,
                  row.beauty.psnr_db, row.table_sss.psnr_db);
    table += line;
    results.push_back({{"scene", row.scene},
                       {"reference", row.reference},
                       {"float", row.floating},
                       {"float_analytic", row.analytic},
                       {"float_vs_reference", {{"beauty", to_json(row.beauty)}, {"sss", to_json(row.sss)}}},
                       {"float_vs_float_analytic", {{"sss", to_json(row.table_sss)}}},
                       {"table_speedup_pass2", speedup}});
  }
  const std::string out = cli.get("out").value_or("out/bench");
  std::filesystem::create_directories(out);
  write_text_file(out + "/bench.json", results.dump(2) + "\n");
  const std::string markdown =
      "# sss bench\n\nSame inputs, same run: reference (double, analytic Rd, every vertex), float-analytic (the "
      "paper's algorithm in float with Rd evaluated directly) and float (the same with the Rd table). The table "
      "speed-up is float-analytic / float pass 2 time (the paper's Table 1: about 12x); 'table alone' is float "
      "against float-analytic, the error the table adds.\n\n" + table;
  write_text_file(out + "/bench.md", markdown);
  std::fputs(table.c_str(), stdout);
  std::printf("wrote %s/bench.json and %s/bench.md\n", out.c_str(), out.c_str());
  return 0;
}

}  // namespace sss
