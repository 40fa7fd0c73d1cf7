#include "host/cli/cli.h"
#include "host/support/errors.h"
#include "host/support/provenance.h"
#include "host/support/content_manifest.h"
#include "host/support/files.h"
#include "host/cli/commands.h"
#include "host/accel/kernel_pipeline.h"
#include "host/flow/fit.h"
#include "host/flow/hls_flow.h"
#include "host/flow/project_script.h"
#include "host/support/install_paths.h"
#include "host/support/metrics.h"
#include "host/render/render.h"
#include "host/cli/scene_options.h"

#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>
#include <optional>

namespace sss {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

const std::vector<OptionSpec>& fit_options() {
  static const std::vector<OptionSpec> specs = with_scene_options({
      {"max-error", "E", "the error bound the fitted hardware must meet (required, > 0)"},
      {"metric", "NAME", "sss_rel_rmse (default: relative RMSE of the SSS term against reference) | beauty_rel_rmse"},
      {"out", "DIR", "output folder (required); written whole at the end, or not at all"},
      {"fps", "F", "frame-rate target that sets the lanes (default: as many lanes as the generic profile)"},
      {"clock-ps", "N", "clock period of the frame model and of XLS scheduling (default 4000)"},
      {"design-cache", "DIR", "HLS results of designs already synthesised, by design hash (default out/design_cache)"},
      {"no-resources", "", "skip the HLS flow (no resources, no saving in the report)"},
      {"jobs", "N", "worker processes of the local Dask cluster that synthesises the designs (default 2)"},
      {"scheduler", "ADDRESS", "synthesise the designs on the workers of this Dask scheduler (tcp://HOST:8786)"},
      {"help", "", "this text"},
  });
  return specs;
}

const std::vector<std::string> kMetrics = {"sss_rel_rmse", "beauty_rel_rmse"};

double measured(const std::string& metric, const RenderedFrame& frame, const RenderedFrame& reference) {
  return metric == "sss_rel_rmse" ? image_error(frame.subsurface, reference.subsurface).rel_rmse
                                  : image_error(frame.beauty, reference.beauty).rel_rmse;
}

void write_json(const std::string& path, const json& value) { write_text_file(path, value.dump(2) + "\n"); }

// The scene as JSON that renders the same from any folder: the mesh path made absolute and
// canonical (so that one design has one cache key however the scene was named).
json portable_scene(const Scene& scene) {
  json root = json::parse(scene.source_text);
  if (!scene.mesh_path.empty()) root["mesh"] = fs::weakly_canonical(fs::absolute(scene.mesh_path)).string();
  return root;
}

// The design cache entry of a scene file and a profile file: a hash of the design's inputs (the
// scene at the flow's image size, and the profile's text) and the clock.
std::string design_entry(const std::string& scene_path, const std::string& profile_path, const std::string& cache, int clock_ps) {
  SceneSource source = read_scene_source(scene_path);
  source.root["camera"]["width"] = 32;
  source.root["camera"]["height"] = 32;
  const auto profile = load_profile(profile_path);
  return cache + "/" + scene_key(parse_scene(source), Mode::Fixed, profile.get()) + "_" + std::to_string(clock_ps);
}

// The HLS flow's options for a design: without co-simulation or place and route.
std::vector<std::string> design_hls_args(const std::string& scene_path, const std::string& profile_path, int clock_ps) {
  return {"--no-ecp5", "--no-cosim", "--vectors", "20", "--width", "32", "--height", "32", "--clock-ps",
          std::to_string(clock_ps), "--scene", scene_path, "--profile", profile_path};
}

// Synthesises the designs whose cache entry is not intact (every file of its SHA256SUMS, which the
// flow writes last), as Dask tasks (scripts/fit_designs.py: local workers, or --scheduler's).
void synthesise_designs(const std::vector<std::pair<std::string, std::vector<std::string>>>& designs, const std::string& cache,
                        const CommandLine& cli) {
  remove_abandoned_partials(cache, false);
  json jobs = json::array();
  for (const auto& [entry, hls_args] : designs) {
    if (const std::optional<std::string> problem = content_manifest_problem(entry)) {
      if (fs::exists(entry))
        std::fprintf(stderr, "fit: the cached design %s cannot be trusted (%s): synthesising it again\n", entry.c_str(),
                     problem->c_str());
      jobs.push_back({{"entry", entry}, {"args", hls_args}});
    } else {
      std::fprintf(stderr, "fit: resources from the cache (%s)\n", entry.c_str());
    }
  }
  if (jobs.empty()) return;
  std::fprintf(stderr, "fit: synthesising %zu design(s) (HLS flow, a minute or two each)\n", jobs.size());
  fs::create_directories(cache);
  const std::string jobs_path = partial_path(cache + "/design_jobs.json");
  write_json(jobs_path, jobs);
  std::vector<std::string> script_args = {executable_path(), jobs_path};
  if (const auto scheduler = cli.get("scheduler")) script_args.insert(script_args.end(), {"--scheduler", *scheduler});
  else script_args.insert(script_args.end(), {"--jobs", std::to_string(cli.get_int("jobs", 2))});
  try {
    run_project_script("fit_designs.py", script_args);
  } catch (...) {
    fs::remove(jobs_path);
    throw;
  }
  fs::remove(jobs_path);
}

// xc7 resources of the whole pipeline (scripts/xls_flow.py's `top`) from a design's cache entry.
json design_resources(const std::string& entry) {
  std::ifstream report(entry + "/hls_report.json");
  const json top = json::parse(report)["top"]["resources_xc7"];
  return {{"lut", top["lut"]}, {"ff", top["ff"]}, {"dsp", top["dsp"]}, {"bram", top["bram"]}, {"design", entry}};
}

std::string markdown_report(const json& r) {
  std::string md = "# Hardware fitted to scene '" + r["scene"].get<std::string>() + "'\n\n";
  char line[512];
  std::snprintf(line, sizeof line, "Bound: %s <= %.4g; measured %.4g (float mode reaches %.4g). Guard bits: %d.\n\n",
                r["error_metric"].get<std::string>().c_str(), r["max_error"].get<double>(), r["measured_error"].get<double>(),
                r["float_error"].get<double>(), r["guard_bits"].get<int>());
  md += line;
  if (r.contains("resources")) {
    md += "| | LUT | FF | DSP | BRAM18 |\n|---|---|---|---|---|\n";
    for (const char* which : {"fitted", "generic"}) {
      const json& x = r["resources"][which];
      std::snprintf(line, sizeof line, "| %s | %d | %d | %d | %d |\n", which, x["lut"].get<int>(), x["ff"].get<int>(),
                    x["dsp"].get<int>(), x["bram"].get<int>());
      md += line;
    }
    const json& s = r["saving_percent"];
    std::snprintf(line, sizeof line, "| saving | %.1f %% | %.1f %% | %.1f %% | %.1f %% |\n\n", s["lut"].get<double>(),
                  s["ff"].get<double>(), s["dsp"].get<double>(), s["bram"].get<double>());
    md += line;
  }
  md += "The fitted profile is profile.json (with scene.json, the scene's algorithm sizes it was fitted to); how each\n"
        "width and size was derived, and every attempt, is in derivation.md.\n";
  return md;
}

}  // namespace

int fit_command(const std::vector<std::string>& args) {
  const CommandLine cli(args, fit_options());
  if (cli.has("help")) {
    std::cout << usage("fit",
                       "Derives the hardware a scene needs to meet an error bound - Rd table range and size, the\n"
                       "widths of every stage, STL/ASL depths, lanes, lights - writes it as a precision profile\n"
                       "(DIR/profile.json, for render --mode fixed and hls) with the scene it was fitted to\n"
                       "(DIR/scene.json), verifies it by rendering in fixed mode against the reference (widening\n"
                       "and retrying while the bound is missed), measures its resources and the generic default\n"
                       "profile's with the HLS flow, and writes DIR/derivation.md, fit_report.json, fit_report.md.",
                       fit_options());
    return 0;
  }
  // Every input is checked before anything is rendered or written.
  if (!cli.has("out") || cli.get("out")->empty()) throw InputError("--out DIR is required");
  if (!cli.has("max-error")) throw InputError("--max-error E is required");
  const double bound = cli.get_double("max-error", 0.0);
  if (!(bound > 0.0) || !std::isfinite(bound))
    throw InputError("--max-error " + *cli.get("max-error") + ": must be a finite number > 0");
  const std::string metric = cli.get("metric").value_or("sss_rel_rmse");
  if (std::find(kMetrics.begin(), kMetrics.end(), metric) == kMetrics.end())
    throw InputError("--metric '" + metric + "': unknown (known: sss_rel_rmse, beauty_rel_rmse)");
  const double fps = cli.get_double("fps", 0.0);
  if (cli.has("fps") && !(fps > 0.0)) throw InputError("--fps " + *cli.get("fps") + ": must be > 0");
  const int clock_ps = cli.get_int("clock-ps", 4000);
  if (clock_ps < 100 || clock_ps > 1000000) throw InputError("--clock-ps " + std::to_string(clock_ps) + ": expected 100 to 1000000");
  if (cli.has("jobs") && cli.get_int("jobs", 0) < 1) throw InputError("--jobs " + *cli.get("jobs") + ": must be at least 1");
  const std::string out = cli.get("out").value();
  // The report is written beside `out` and renamed into place at the end.
  prepare_output_directory(fs::path(out).parent_path().empty() ? "." : fs::path(out).parent_path().string());
  const std::string cache = cli.get("design-cache").value_or("out/design_cache");
  const Scene scene = scene_from_options(cli);
  const auto generic = load_profile("default");
  check_scene_fits(scene, *generic);
  const json generic_json = json::parse(generic->source_text);

  std::vector<std::string> log;
  auto note = [&](const std::string& line) {
    std::fprintf(stderr, "fit: %s\n", line.c_str());
    log.push_back(line);
  };
  PreparedFrame inputs = prepare_frame(scene);
  const AlgorithmParams original = scene.algorithm;
  std::fprintf(stderr, "fit: rendering the reference and float mode of '%s' (%dx%d)\n", scene.name.c_str(),
               scene.camera.width, scene.camera.height);
  const RenderedFrame reference = render_frame(inputs, Mode::Reference);
  const RenderedFrame floating = render_frame(inputs, Mode::Float);
  const double float_error = measured(metric, floating, reference);
  if (bound < float_error) {
    char message[256];
    std::snprintf(message, sizeof message, "--max-error %g is tighter than float mode itself reaches on scene '%s': %s = %.4g",
                  bound, scene.name.c_str(), metric.c_str(), float_error);
    throw InputError(message);
  }
  note("scene '" + scene.name + "', bound " + metric + " <= " + std::to_string(bound) + "; float mode reaches " +
       std::to_string(float_error));

  // The STL from the spacing the material needs (README "Sample spacing"): where fewer samples than
  // the scene's capacity reach it, and float mode with them keeps within a quarter of the margin,
  // the STL shrinks to them.
  RenderedFrame sized = floating;
  {
    const nlohmann::json& spacing = floating.sample_spacing;
    const int needed = static_cast<int>(std::min(spacing["samples_needed"].get<double>(), 1e9));
    const double stl_budget = float_error + 0.25 * (bound - float_error);
    if (needed < original.stl_capacity) {
      inputs.scene.algorithm.stl_capacity = std::max(needed, 1);
      RenderedFrame fewer = render_frame(inputs, Mode::Float);
      const double e = measured(metric, fewer, reference);
      note("STL: " + scene.material.name + " needs samples " + std::to_string(spacing["needed_mm"].get<double>()) +
           " mm apart, " + std::to_string(needed) + " of them; float error with them " + std::to_string(e) +
           (e <= stl_budget ? " <= " : " > ") + std::to_string(stl_budget));
      if (e <= stl_budget) sized = std::move(fewer);
      else inputs.scene.algorithm.stl_capacity = original.stl_capacity;
    } else {
      note("STL: " + scene.material.name + " needs samples " + std::to_string(spacing["needed_mm"].get<double>()) +
           " mm apart, " + std::to_string(needed) + " of them; the capacity " + std::to_string(original.stl_capacity) +
           " cannot reach it (" + std::to_string(floating.sss.mean_sample_spacing_mm) +
           " mm): the footprint stands in, the float error above includes it");
    }
  }
  const SceneBounds bounds = scene_bounds(inputs, sized.sss.radiance);
  FitSizes sizes;
  sizes.interpolate = original.table_interpolation;
  sizes.asl_depth = 1 << static_cast<int>(std::ceil(std::log2(std::max(bounds.lit_count, 1))));
  note("STL depth " + std::to_string(bounds.stl_count) + " (the scene's samples); ASL depth " + std::to_string(sizes.asl_depth) +
       " (" + std::to_string(bounds.lit_count) + " samples above the threshold, to the next power of two); lights " +
       std::to_string(bounds.lights) + "; channels 3 (the kernels are RGB)");
  if (fps > 0.0) {
    sizes.lanes = lanes_for_frame_rate(describe_pipeline(scene, *generic), bounds, fps, 1e12 / clock_ps, nominal_unit_latency());
    if (sizes.lanes < 1 || sizes.lanes > 1024)
      throw InputError("--fps " + *cli.get("fps") + ": out of reach at " + std::to_string(clock_ps) + " ps");
    note("lanes " + std::to_string(sizes.lanes) + ": the fewest that reach " + *cli.get("fps") +
         " fps in the cycle model (hls/pipeline/schedule.h) with the nominal unit latencies");
  } else {
    sizes.lanes = generic->lanes;
    note("lanes " + std::to_string(sizes.lanes) + ": the generic profile's (no --fps target), so the same frame rate");
  }

  // Attempts widen every fraction by two guard bits, and a signal that saturated by an integer bit.
  const std::string partial = partial_path(out);
  remove_abandoned_partials(fs::path(out).parent_path().empty() ? "." : fs::path(out).parent_path().string(), false,
                            fs::path(out).filename().string());
  fs::remove_all(partial);
  fs::create_directories(partial);
  try {
  std::map<std::string, int> extra_int_bits;
  double error = 0.0;
  int guard = 2;
  json scene_json = portable_scene(scene);
  std::optional<RenderedFrame> fitted;
  for (;; guard += 2) {
    if (guard > 16)
      throw std::runtime_error("no fitted profile met " + metric + " <= " + std::to_string(bound) + " on scene '" +
                               scene.name + "' with up to 16 guard bits (last: " + std::to_string(error) + ")");
    note("attempt with " + std::to_string(guard) + " guard bits");
    sizes.entry_frac = fitted_entry_frac(scene.material, table_range_mm(scene, inputs.mesh), bound, guard);
    sizes.table_range_mm = fitted_table_range_mm(scene.material, sizes.entry_frac, bounds.extent_mm, log);
    // The smallest table whose float error keeps half the margin between float mode and the bound.
    const double table_budget = float_error + 0.5 * (bound - float_error);
    inputs.scene.algorithm.table_range_mm = sizes.table_range_mm;
    for (sizes.table_size = 32;; sizes.table_size *= 2) {
      inputs.scene.algorithm.table_size = sizes.table_size;
      const double e = measured(metric, render_frame(inputs, Mode::Float), reference);
      note("  table " + std::to_string(sizes.table_size) + " entries: float error " + std::to_string(e) +
           (e <= table_budget ? " <= " : " > ") + std::to_string(table_budget));
      if (e <= table_budget || sizes.table_size >= generic->table_depth) break;
    }
    json profile = fitted_profile(generic_json, bounds, scene.material, sizes, bound, guard, extra_int_bits, log);
    // Its own name, so that a message about the profile (and a design's report) does not call it the generic one.
    profile["name"] = scene.name + "_fitted";
    char bound_text[32];
    std::snprintf(bound_text, sizeof bound_text, "%g", bound);
    profile["description"] = "Fitted by sss fit to scene '" + scene.name + "': " + metric + " <= " + bound_text +
                             " against the converged reference (derivation.md beside it).";
    write_json(partial + "/profile.json", profile);
    auto loaded = load_profile(partial + "/profile.json");
    inputs.scene.algorithm.asl_capacity = std::min(original.asl_capacity, sizes.asl_depth);
    inputs.scene.algorithm.stl_capacity = bounds.stl_count;
    fitted = render_frame(inputs, Mode::Fixed, loaded.get());
    error = measured(metric, *fitted, reference);
    const json saturation = loaded->saturation_report();
    note("  fixed mode with the fitted profile: " + metric + " " + std::to_string(error) + ", " +
         std::to_string(loaded->total_saturations()) + " saturations");
    if (error <= bound) break;
    for (auto kernel = saturation.begin(); kernel != saturation.end(); ++kernel)
      for (auto signal = (*kernel)["signals"].begin(); signal != (*kernel)["signals"].end(); ++signal) {
        ++extra_int_bits[kernel.key() + "." + signal.key()];
        note("  " + kernel.key() + "." + signal.key() + " saturated: one more integer bit");
      }
  }
  scene_json["name"] = scene.name + "_fitted";
  scene_json["algorithm"]["table_size"] = inputs.scene.algorithm.table_size;
  scene_json["algorithm"]["table_range_mm"] = inputs.scene.algorithm.table_range_mm;
  scene_json["algorithm"]["asl_capacity"] = inputs.scene.algorithm.asl_capacity;
  scene_json["algorithm"]["stl_capacity"] = inputs.scene.algorithm.stl_capacity;
  write_json(partial + "/scene.json", scene_json);
  json generic_scene = portable_scene(scene);
  write_json(partial + "/generic_scene.json", generic_scene);
  write_frame_images(*fitted, partial + "/fitted", scene.exposure);
  write_frame_images(reference, partial + "/reference", scene.exposure);

  json report = {{"provenance", provenance()}, {"scene", scene.name}, {"max_error", bound}, {"measured_error", error}, {"error_metric", metric},
                 {"float_error", float_error}, {"guard_bits", guard},
                 {"fitted", {{"profile", "profile.json"}, {"scene", "scene.json"}, {"table_size", sizes.table_size},
                             {"table_range_mm", sizes.table_range_mm}, {"lanes", sizes.lanes}, {"asl_depth", sizes.asl_depth},
                             {"stl_depth", bounds.stl_count}}},
                 {"generic", {{"profile", generic->path}, {"scene", "generic_scene.json"}, {"table_size", original.table_size},
                              {"table_range_mm", table_range_mm(scene, inputs.mesh)}, {"lanes", generic->lanes}}}};
  if (!cli.has("no-resources")) {
      const std::string fitted_entry = design_entry(partial + "/scene.json", partial + "/profile.json", cache, clock_ps);
      const std::string generic_entry = design_entry(partial + "/generic_scene.json", generic->path, cache, clock_ps);
      synthesise_designs({{fitted_entry, design_hls_args(partial + "/scene.json", partial + "/profile.json", clock_ps)},
                          {generic_entry, design_hls_args(partial + "/generic_scene.json", generic->path, clock_ps)}},
                         cache, cli);
      const json fitted_resources = design_resources(fitted_entry);
      const json generic_resources = design_resources(generic_entry);
      report["resources"] = {{"fitted", fitted_resources}, {"generic", generic_resources}};
      for (const char* key : {"lut", "ff", "dsp", "bram"}) {
        const double g = generic_resources[key].get<double>(), f = fitted_resources[key].get<double>();
        report["saving_percent"][key] = g > 0.0 ? 100.0 * (g - f) / g : 0.0;
      }
      note("resources fitted / generic: LUT " + fitted_resources["lut"].dump() + " / " + generic_resources["lut"].dump() +
           ", FF " + fitted_resources["ff"].dump() + " / " + generic_resources["ff"].dump() + ", DSP " +
           fitted_resources["dsp"].dump() + " / " + generic_resources["dsp"].dump() + ", BRAM " +
           fitted_resources["bram"].dump() + " / " + generic_resources["bram"].dump());
  }
  std::string derivation = "# Derivation of the fitted hardware for scene '" + scene.name + "'\n\n";
  for (const std::string& line : log) derivation += "    " + line + "\n";
  write_text_file(partial + "/derivation.md", derivation);
  write_text_file(partial + "/fit_report.md", markdown_report(report));
  write_json(partial + "/fit_report.json", report);
  fs::remove_all(out);
  fs::rename(partial, out);
  std::printf("fit: %s %.4g <= %.4g on '%s' (float reaches %.4g); wrote %s/profile.json, scene.json, derivation.md, "
              "fit_report.json and fit_report.md\n", metric.c_str(), error, bound, scene.name.c_str(), float_error, out.c_str());
  } catch (...) {
    fs::remove_all(partial);  // nothing half-written: DIR appears whole or not at all
    throw;
  }
  return 0;
}

}  // namespace sss
