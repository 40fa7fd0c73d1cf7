#include "host/cli/commands.h"
#include "host/support/errors.h"
#include "host/support/content_manifest.h"
#include "host/support/files.h"
#include "host/cli/cli.h"
#include "host/support/metrics.h"
#include "host/render/render.h"
#include "host/render/render_page.h"
#include "host/cli/scene_options.h"

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>

namespace sss {
namespace {

const std::vector<OptionSpec>& render_options() {
  static const std::vector<OptionSpec> specs = with_scene_options({
      {"mode", "MODE", "reference | float | float-analytic | fixed | rtl (default float)"},
      {"profile", "NAME|FILE", "precision profile of fixed mode: data/profiles/NAME.json or a file (default: default)"},
      {"out", "DIR", "output folder (default out)"},
      {"dump-vectors", "DIR", "fixed mode: write every kernel's input and output streams to DIR (for co-simulation)"},
      {"rtl-dir", "DIR", "rtl mode: the HLS flow's folder (Verilog, bench, the frame's streams; default OUT/rtl)"},
      {"compare", "MODE", "also render MODE (default reference), or reuse its cached result, and compare", true},
      {"help", "", "this text"},
  });
  return specs;
}

// Renders `mode` into `dir` unless `dir` already holds that mode's result for this very scene.
RenderedFrame cached_frame(const PreparedFrame& inputs, Mode mode, Profile* profile, const std::string& dir,
                   const std::string& key, bool& reused) {
  const std::string report_path = dir + "/report.json";
  // Reused only when its SHA256SUMS vouches for every file and its key is this scene's.
  const std::optional<std::string> problem = content_manifest_problem(dir);
  if (!problem) {
    try {
      const nlohmann::json report = nlohmann::json::parse(read_text_file(report_path, kMaxJsonFileBytes, "cached report"));
      if (report.value("scene_key", "") == key) {
        RenderedFrame frame;
        frame.mode = mode;
        frame.beauty = read_image(dir + "/beauty.exr");
        frame.subsurface = read_image(dir + "/sss.exr");
        reused = true;
        return frame;
      }
    } catch (const std::exception& error) {
      std::fprintf(stderr, "render: the cached %s result in %s cannot be read (%s): rendering it again\n",
                   mode_name(mode).c_str(), dir.c_str(), error.what());
    }
  } else if (std::filesystem::exists(report_path)) {
    std::fprintf(stderr, "render: the cached %s result in %s cannot be trusted (%s): rendering it again\n",
                 mode_name(mode).c_str(), dir.c_str(), problem->c_str());
  }
  reused = false;
  std::filesystem::remove(dir + "/" + kContentManifest);
  RenderedFrame frame = render_frame(inputs, mode, profile, mode == Mode::Rtl ? dir + "/rtl" : "");
  std::vector<std::string> written = write_frame_images(frame, dir, inputs.scene.exposure);
  nlohmann::json report = frame_report(inputs, frame, profile);
  report["scene_key"] = key;
  write_text_file(report_path, report.dump(2) + "\n");
  written.push_back("report.json");
  write_content_manifest(dir, written);
  return frame;
}

}  // namespace

int render_command(const std::vector<std::string>& args) {
  const CommandLine cli(args, render_options());
  if (cli.has("help")) {
    std::cout << usage("render", "Renders a scene with the paper's two-pass subsurface algorithm and writes\n"
                                 "beauty.png/.exr, sss.png/.exr, surface.png, report.json and report.md (a page with the\n"
                                 "images, the differences against --compare and the numbers) into --out.",
                       render_options());
    return 0;
  }
  const Mode mode = parse_mode(cli.get("mode").value_or("float"));
  std::optional<Mode> compare;
  if (cli.has("compare")) {
    const std::string name = cli.get("compare").value();
    compare = parse_mode(name.empty() ? "reference" : name);
    if (*compare == mode) throw InputError("--compare " + mode_name(mode) + ": a mode compared with itself");
  }
  const Scene scene = scene_from_options(cli);
  const std::string out = cli.get("out").value_or("out");
  prepare_output_directory(out);
  remove_abandoned_partials(out, false);
  std::unique_ptr<Profile> profile;
  if (mode == Mode::Fixed || mode == Mode::Rtl || compare == Mode::Fixed || compare == Mode::Rtl) {
    profile = load_profile(cli.get("profile").value_or("default"));
    check_scene_fits(scene, *profile);
  }

  std::fprintf(stderr, "rendering '%s' (%dx%d) in %s mode\n", scene.name.c_str(), scene.camera.width,
               scene.camera.height, mode_name(mode).c_str());
  const PreparedFrame inputs = prepare_frame(scene);
  const std::string dump_dir = cli.get("dump-vectors").value_or("");
  if (!dump_dir.empty() && mode != Mode::Fixed) throw InputError("--dump-vectors needs --mode fixed");
  const RenderedFrame frame = render_frame(inputs, mode, profile.get(), mode == Mode::Rtl ? cli.get("rtl-dir").value_or(out + "/rtl") : dump_dir);
  nlohmann::json report = frame_report(inputs, frame, profile.get());
  report["scene_key"] = scene_key(scene, mode, profile.get());

  std::optional<RenderedFrame> yardstick;
  if (compare) {
    const std::string dir = out + "/compare_" + mode_name(*compare);
    bool reused = false;
    yardstick = cached_frame(inputs, *compare, profile.get(), dir, scene_key(scene, *compare, profile.get()), reused);
    std::fprintf(stderr, "%s %s result in %s\n", reused ? "reused the cached" : "rendered the", mode_name(*compare).c_str(),
                 dir.c_str());
    const ImageError beauty = image_error(frame.beauty, yardstick->beauty);
    const ImageError sss = image_error(frame.subsurface, yardstick->subsurface);
    report["compare"] = {{"mode", mode_name(*compare)}, {"beauty", to_json(beauty)}, {"sss", to_json(sss)},
                         {"cached", reused}};
  }

  // An earlier run's results go first: a run killed on the way must not leave a folder that looks complete.
  for (const char* result : {kContentManifest, "report.json"}) std::filesystem::remove(out + "/" + result);
  std::vector<std::string> written = write_frame_images(frame, out, scene.exposure);
  if (yardstick) report["compare"]["diff_full_scale"] = write_difference_images(frame, *yardstick, out);
  write_render_page(out, report);
  write_text_file(out + "/report.json", report.dump(2) + "\n");
  written.insert(written.end(), {"report.md", "report.json"});
  write_content_manifest(out, written);  // last: a folder whose SHA256SUMS holds is complete

  std::string overflow;
  if (frame.sss.asl_overflow) overflow = " (" + std::to_string(frame.sss.asl_overflow) + " over capacity)";
  std::printf("%s: %d x %d, %zu visible pixels, STL %d, ASL %d%s, %.0f ms\n", mode_name(mode).c_str(),
              scene.camera.width, scene.camera.height, inputs.pixels.size(), frame.sss.stl_count, frame.sss.asl_count,
              overflow.c_str(), report["time_ms"]["total"].get<double>());
  if (compare) {
    auto psnr = [&](const char* part) {
      const nlohmann::json& value = report["compare"][part]["psnr_db"];
      return value.is_null() ? INFINITY : value.get<double>();
    };
    std::printf("against %s: beauty PSNR %.2f dB, rel. RMSE %.4f; SSS term PSNR %.2f dB, rel. RMSE %.4f\n",
                mode_name(*compare).c_str(), psnr("beauty"), report["compare"]["beauty"]["rel_rmse"].get<double>(),
                psnr("sss"), report["compare"]["sss"]["rel_rmse"].get<double>());
  }
  std::printf("wrote %s/beauty.png, beauty.exr, sss.png, sss.exr, surface.png%s, report.json and report.md\n", out.c_str(),
              compare ? ", diff_beauty.png, diff_sss.png (colour bars colour_bar_*.svg)" : "");
  return 0;
}

}  // namespace sss
