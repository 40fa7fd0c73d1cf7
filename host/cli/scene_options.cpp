#include "host/cli/scene_options.h"
#include "host/support/errors.h"

#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <sstream>
#include <stdexcept>

namespace sss {

std::vector<OptionSpec> with_scene_options(std::vector<OptionSpec> specs) {
  const std::vector<OptionSpec> shared = {
      {"scene", "FILE|NAME", "scene file, or a built-in scene: default, slab, sphere (default: default)"},
      {"mesh", "FILE", "replace the scene's object by this PLY or OBJ mesh"},
      {"width", "N", "image width in pixels"},
      {"height", "N", "image height in pixels"},
      {"lights", "N|SPECS", "keep the scene's first N lights, or replace them: 'dir:dx,dy,dz[:r,g,b];point:x,y,z[:r,g,b]'"},
      {"stl-size", "N", "Sampling Target List capacity (default 2048)"},
      {"asl-size", "N", "Adaptive Sampling List capacity (default 2048)"},
      {"sampling", "NAME", "auto | linear | random | grid | normal | grid+normal"},
      {"grid-cells", "N", "cells per axis of the grid strategies (default: largest that fits)"},
      {"table-size", "N", "Rd table entries (default 1024)"},
      {"table-range", "MM", "Rd table range in mm (default: automatic)"},
      {"table-mapping", "NAME", "Rd table address: r (paper) | r2 | log_r2"},
      {"interpolate", "", "interpolate between Rd table words (r and r2 mappings)"},
      {"relax", "N", "Lloyd steps centring each STL sample on its area when the mesh is subsampled (default 3)"},
      {"coverage-rays", "N", "occlusion rays per light over each STL sample's area, V = the fraction that reach the light (default 8; 1: the sample's own, the paper's)"},
      {"footprint", "NAME", "what a sample's Rd stands for: gaussian (its area, default) | point (the paper's)"},
      {"near-field", "NAME", "Rd near x_out from: pixel (the irradiance of the pixels around it, default) | samples (the paper's)"},
      {"threshold", "E", "ASL irradiance threshold (default 0: every lit sample)"},
      {"sss-stride", "N", "pass 2 evaluates every N-th pixel of every N-th row, the rest interpolated (default 1: all)"},
      {"reference-tolerance", "T", "reference mode: bound on its error relative to the SSS term (default 0.01)"},
  };
  specs.insert(specs.end() - 1, shared.begin(), shared.end());  // keep --help last
  return specs;
}

namespace {

nlohmann::json lights_override(const nlohmann::json& current, const std::string& value) {
  if (!value.empty() && value.find(':') == std::string::npos) {
    std::size_t used = 0;
    int count = -1;
    try {
      count = std::stoi(value, &used);
    } catch (const std::exception&) {
    }
    if (used != value.size() || count < 0)
      throw InputError("--lights '" + value + "': expected a count or light specs");
    if (!current.is_array() || count > static_cast<int>(current.size()))
      throw InputError("--lights " + value + ": the scene has only " +
                               std::to_string(current.is_array() ? current.size() : 0) + " lights");
    return nlohmann::json(std::vector<nlohmann::json>(current.begin(), current.begin() + count));
  }
  nlohmann::json lights = nlohmann::json::array();
  std::stringstream specs(value);
  std::string spec;
  while (std::getline(specs, spec, ';'))
    if (!spec.empty()) lights.push_back(light_spec_json(spec));
  return lights;
}

}  // namespace

Scene scene_from_options(const CommandLine& cli) {
  SceneSource source = read_scene_source(cli.get("scene").value_or("default"));
  nlohmann::json& root = source.root;
  if (!root.is_object()) throw InputError(source.where + ": the scene must be a JSON object");
  if (const auto mesh = cli.get("mesh")) {
    root.erase("shape");
    root["mesh"] = std::filesystem::absolute(*mesh).string();
  }
  if (cli.has("width")) root["camera"]["width"] = cli.get_int("width", 0);
  if (cli.has("height")) root["camera"]["height"] = cli.get_int("height", 0);
  if (const auto lights = cli.get("lights")) root["lights"] = lights_override(root.value("lights", nlohmann::json()), *lights);
  if (cli.has("stl-size")) root["algorithm"]["stl_capacity"] = cli.get_int("stl-size", 0);
  if (cli.has("asl-size")) root["algorithm"]["asl_capacity"] = cli.get_int("asl-size", 0);
  if (const auto sampling = cli.get("sampling")) root["algorithm"]["sampling"] = *sampling;
  if (cli.has("grid-cells")) root["algorithm"]["grid_cells"] = cli.get_int("grid-cells", 0);
  if (cli.has("table-size")) root["algorithm"]["table_size"] = cli.get_int("table-size", 0);
  if (cli.has("table-range")) root["algorithm"]["table_range_mm"] = cli.get_double("table-range", 0.0);
  if (const auto mapping = cli.get("table-mapping")) root["algorithm"]["table_mapping"] = *mapping;
  if (cli.has("interpolate")) root["algorithm"]["table_interpolation"] = true;
  if (cli.has("relax")) root["algorithm"]["relaxation_steps"] = cli.get_int("relax", 0);
  if (cli.has("coverage-rays")) root["algorithm"]["coverage_rays"] = cli.get_int("coverage-rays", 0);
  if (const auto footprint = cli.get("footprint")) root["algorithm"]["footprint"] = *footprint;
  if (const auto near_field = cli.get("near-field")) root["algorithm"]["near_field"] = *near_field;
  if (cli.has("threshold")) root["algorithm"]["threshold"] = cli.get_double("threshold", 0.0);
  if (cli.has("sss-stride")) root["algorithm"]["output_stride"] = cli.get_int("sss-stride", 1);
  if (cli.has("reference-tolerance"))
    root["algorithm"]["reference_tolerance"] = cli.get_double("reference-tolerance", 0.0);
  return parse_scene(source);
}

std::string scene_key(const Scene& scene, Mode mode, const Profile* profile) {
  // FNV-1a over the effective scene JSON, the mode and the profile. The reference ignores the
  // paper's approximations (table, threshold, STL and ASL, sampling), so its key does too: one
  // cached reference serves a whole sweep over them.
  std::string text = scene.source_text;
  if (mode == Mode::Reference) {  // (the JSON was produced by parse_scene, so it parses)
    nlohmann::json root = nlohmann::json::parse(text);
    if (root.contains("algorithm")) {
      nlohmann::json& a = root["algorithm"];
      for (const char* approximation : {"table_size", "table_range_mm", "table_mapping", "table_interpolation",
                                        "table_log_mantissa_bits", "threshold", "asl_capacity", "sampling", "grid_cells",
                                        "normal_bins", "stl_capacity", "seed", "virtual_points", "footprint",
                                        "near_field", "relaxation_steps", "coverage_rays", "output_stride"})
        a.erase(approximation);
      if (a.empty()) root.erase("algorithm");  // as if none of them had been given
    }
    text = root.dump();
  }
  uint64_t hash = 14695981039346656037ull;
  const std::string profile_text = (mode == Mode::Fixed || mode == Mode::Rtl) && profile ? profile->source_text : "";
  for (char c : text + "|" + mode_name(mode) + "|" + profile_text) hash = (hash ^ static_cast<unsigned char>(c)) * 1099511628211ull;
  char key[17];
  std::snprintf(key, sizeof key, "%016llx", static_cast<unsigned long long>(hash));
  return key;
}

}  // namespace sss
