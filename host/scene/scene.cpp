#include "host/scene/scene.h"
#include "host/support/files.h"
#include "host/support/errors.h"

#include <nlohmann/json.hpp>

#include <glm/gtc/matrix_transform.hpp>

#include <filesystem>
#include <fstream>
#include <map>
#include <set>
#include <sstream>
#include <stdexcept>

namespace sss {
namespace {

using nlohmann::json;

// The built-in default scene: a bulb of skin-like material, thick at one end and thin at the
// other, lit from behind (the thin tip glows through) and from the side.
constexpr const char* kDefaultScene = R"({
  "name": "default",
  "shape": {"type": "bulb", "size": 30, "resolution": 36},
  "mm_per_unit": 1.0,
  "material": "skin1",
  "lights": [
    {"type": "directional", "direction": [-0.3, -0.35, 1.0], "intensity": [2.0, 2.0, 2.0]},
    {"type": "directional", "direction": [1.0, -0.3, -0.5], "intensity": [1.0, 1.0, 1.0]}
  ],
  "camera": {"eye": [0, 4, 40], "target": [0, 0, 0], "up": [0, 1, 0], "fov_y": 45, "width": 512, "height": 512},
  "surface": {"diffuse": 0.04, "specular": 0.6, "shininess": 80},
  "background": [0.004, 0.004, 0.005],
  "exposure": 4.0
})";

// A thin slab lit from behind: the simplest translucency test.
constexpr const char* kSlabScene = R"({
  "name": "slab",
  "shape": {"type": "slab", "size": 40, "thickness": 4, "resolution": 48},
  "mm_per_unit": 1.0,
  "material": "skin1",
  "lights": [{"type": "directional", "direction": [0.0, 0.0, 1.0], "intensity": [1, 1, 1]}],
  "camera": {"eye": [0, 0, 80], "target": [0, 0, 0], "up": [0, 1, 0], "fov_y": 36, "width": 256, "height": 256}
})";

// A marble sphere lit from the side.
constexpr const char* kSphereScene = R"({
  "name": "sphere",
  "shape": {"type": "sphere", "size": 10, "resolution": 64},
  "mm_per_unit": 1.0,
  "material": "marble",
  "lights": [{"type": "directional", "direction": [-1.0, -0.3, -0.3], "intensity": [1, 1, 1]}],
  "camera": {"eye": [0, 0, 40], "target": [0, 0, 0], "up": [0, 1, 0], "fov_y": 36, "width": 256, "height": 256}
})";

const std::map<std::string, const char*>& builtin_scenes() {
  static const std::map<std::string, const char*> scenes = {
      {"default", kDefaultScene}, {"slab", kSlabScene}, {"sphere", kSphereScene}};
  return scenes;
}

void require_known_keys(const json& object, const std::set<std::string>& known, const std::string& where) {
  for (auto it = object.begin(); it != object.end(); ++it)
    if (!known.count(it.key())) {
      std::string list;
      for (const std::string& k : known) list += (list.empty() ? "" : ", ") + k;
      throw InputError(where + ": unknown field '" + it.key() + "' (known: " + list + ")");
    }
}

double number(const json& value, const std::string& where) {
  if (!value.is_number()) throw InputError(where + ": expected a number");
  return value.get<double>();
}

int integer(const json& value, const std::string& where, int lo, int hi) {
  if (!value.is_number_integer()) throw InputError(where + ": expected an integer");
  const long long v = value.get<long long>();
  if (v < lo || v > hi)
    throw InputError(where + ": " + std::to_string(v) + " is outside [" + std::to_string(lo) + ", " +
                             std::to_string(hi) + "]");
  return static_cast<int>(v);
}

glm::vec3 vec3(const json& value, const std::string& where) {
  if (value.is_number()) {
    const float s = static_cast<float>(value.get<double>());
    return {s, s, s};
  }
  if (!value.is_array() || value.size() != 3) throw InputError(where + ": expected [x, y, z]");
  return {static_cast<float>(number(value[0], where)), static_cast<float>(number(value[1], where)),
          static_cast<float>(number(value[2], where))};
}

glm::mat4 parse_transform(const json& value, const std::string& where) {
  require_known_keys(value, {"translate", "rotate_degrees", "scale"}, where);
  glm::mat4 m(1.0f);
  if (value.contains("translate")) m = glm::translate(m, vec3(value["translate"], where + ".translate"));
  if (value.contains("rotate_degrees")) {
    const glm::vec3 r = vec3(value["rotate_degrees"], where + ".rotate_degrees");
    m = glm::rotate(m, glm::radians(r.z), {0, 0, 1});
    m = glm::rotate(m, glm::radians(r.y), {0, 1, 0});
    m = glm::rotate(m, glm::radians(r.x), {1, 0, 0});
  }
  if (value.contains("scale")) m = glm::scale(m, vec3(value["scale"], where + ".scale"));
  return m;
}

Light parse_light(const json& value, const std::string& where) {
  require_known_keys(value, {"type", "direction", "position", "intensity"}, where);
  Light light;
  const std::string type = value.value("type", "directional");
  if (type == "directional") {
    light.type = Light::Type::Directional;
    light.direction = vec3(value.at("direction"), where + ".direction");
    if (glm::length(light.direction) <= 0.0f) throw InputError(where + ".direction: must not be zero");
    light.direction = glm::normalize(light.direction);
  } else if (type == "point") {
    light.type = Light::Type::Point;
    light.position = vec3(value.at("position"), where + ".position");
  } else {
    throw InputError(where + ".type: '" + type + "' is not 'directional' or 'point'");
  }
  if (value.contains("intensity")) light.intensity = vec3(value["intensity"], where + ".intensity");
  for (int c = 0; c < 3; ++c)
    if (!(light.intensity[c] >= 0.0f) || !std::isfinite(light.intensity[c]))
      throw InputError(where + ".intensity: must be finite and >= 0");
  return light;
}

Camera parse_camera(const json& value, const std::string& where) {
  require_known_keys(value, {"eye", "target", "up", "fov_y", "width", "height"}, where);
  Camera camera;
  if (value.contains("eye")) camera.eye = vec3(value["eye"], where + ".eye");
  if (value.contains("target")) camera.target = vec3(value["target"], where + ".target");
  if (value.contains("up")) camera.up = vec3(value["up"], where + ".up");
  if (value.contains("fov_y")) camera.fov_y_degrees = static_cast<float>(number(value["fov_y"], where + ".fov_y"));
  if (value.contains("width")) camera.width = integer(value["width"], where + ".width", 1, 16384);
  if (value.contains("height")) camera.height = integer(value["height"], where + ".height", 1, 16384);
  if (!(camera.fov_y_degrees > 0.0f && camera.fov_y_degrees < 180.0f))
    throw InputError(where + ".fov_y: must be in (0, 180) degrees");
  if (glm::length(camera.target - camera.eye) <= 0.0f) throw InputError(where + ": eye equals target");
  if (glm::length(glm::cross(camera.target - camera.eye, camera.up)) <= 0.0f)
    throw InputError(where + ".up: parallel to the viewing direction");
  return camera;
}

AlgorithmParams parse_algorithm(const json& value, const std::string& where) {
  require_known_keys(value, {"stl_capacity", "sampling", "grid_cells", "normal_bins", "seed", "virtual_points",
                             "asl_capacity", "threshold", "table_size", "table_range_mm", "table_mapping",
                             "table_interpolation", "table_log_mantissa_bits", "footprint", "near_field", "reference_tolerance", "relaxation_steps", "coverage_rays", "output_stride"},
                     where);
  AlgorithmParams a;
  if (value.contains("stl_capacity")) a.stl_capacity = integer(value["stl_capacity"], where + ".stl_capacity", 1, 1 << 24);
  if (value.contains("sampling")) a.strategy = parse_strategy(value["sampling"].get<std::string>());
  if (value.contains("grid_cells")) a.grid_cells = integer(value["grid_cells"], where + ".grid_cells", 0, 1024);
  if (value.contains("normal_bins")) a.normal_bins = integer(value["normal_bins"], where + ".normal_bins", 2, 1 << 16);
  if (value.contains("seed")) a.seed = value["seed"].get<uint64_t>();
  if (value.contains("virtual_points")) a.virtual_points = value["virtual_points"].get<bool>();
  if (value.contains("asl_capacity")) a.asl_capacity = integer(value["asl_capacity"], where + ".asl_capacity", 1, 1 << 24);
  if (value.contains("threshold")) a.threshold = number(value["threshold"], where + ".threshold");
  if (value.contains("table_size")) a.table_size = integer(value["table_size"], where + ".table_size", 1, 1 << 20);
  if (value.contains("table_range_mm")) a.table_range_mm = number(value["table_range_mm"], where + ".table_range_mm");
  if (value.contains("table_mapping")) a.table_mapping = parse_table_mapping(value["table_mapping"].get<std::string>());
  if (value.contains("table_interpolation")) a.table_interpolation = value["table_interpolation"].get<bool>();
  if (value.contains("table_log_mantissa_bits"))
    a.table_log_mantissa_bits = integer(value["table_log_mantissa_bits"], where + ".table_log_mantissa_bits", 0, 16);
  if (value.contains("relaxation_steps"))
    a.relaxation_steps = integer(value["relaxation_steps"], where + ".relaxation_steps", 0, 64);
  if (value.contains("coverage_rays")) a.coverage_rays = integer(value["coverage_rays"], where + ".coverage_rays", 1, 64);
  if (value.contains("footprint")) a.footprint = parse_footprint(value["footprint"].get<std::string>());
  if (value.contains("near_field")) a.near_field = parse_near_field(value["near_field"].get<std::string>());
  if (value.contains("output_stride")) a.output_stride = integer(value["output_stride"], where + ".output_stride", 1, 16);
  if (value.contains("reference_tolerance")) {
    a.reference_tolerance = number(value["reference_tolerance"], where + ".reference_tolerance");
    if (!(a.reference_tolerance >= 1e-5 && a.reference_tolerance <= 0.5))
      throw InputError(where + ".reference_tolerance: must be in [1e-5, 0.5]");
  }
  if (!(a.table_range_mm >= 0.0)) throw InputError(where + ".table_range_mm: must be >= 0 (0 = automatic)");
  if (!(a.threshold >= 0.0)) throw InputError(where + ".threshold: must be >= 0");
  return a;
}

}  // namespace

SamplingStrategy parse_strategy(const std::string& name) {
  static const std::map<std::string, SamplingStrategy> names = {
      {"auto", SamplingStrategy::Auto},     {"linear", SamplingStrategy::Linear},
      {"random", SamplingStrategy::Random}, {"grid", SamplingStrategy::Grid},
      {"normal", SamplingStrategy::Normal}, {"grid+normal", SamplingStrategy::GridNormal}};
  const auto it = names.find(name);
  if (it == names.end())
    throw InputError("unknown sampling strategy '" + name + "' (known: auto, linear, random, grid, normal, grid+normal)");
  return it->second;
}

int log_mantissa_bits(const AlgorithmParams& params) {
  if (params.table_log_mantissa_bits >= 0) return params.table_log_mantissa_bits;
  int bits = 0;
  while ((params.table_size >> (bits + 1)) >= 16 && params.table_size % (1 << (bits + 1)) == 0) ++bits;
  return bits;
}

SampleFootprint parse_footprint(const std::string& name) {
  if (name == "point") return SampleFootprint::Point;
  if (name == "gaussian") return SampleFootprint::Gaussian;
  throw InputError("unknown sample footprint '" + name + "' (known: point, gaussian)");
}

std::string footprint_name(SampleFootprint footprint) { return footprint == SampleFootprint::Point ? "point" : "gaussian"; }

NearField parse_near_field(const std::string& name) {
  if (name == "samples") return NearField::Samples;
  if (name == "pixel") return NearField::Pixel;
  throw InputError("unknown near field '" + name + "' (known: pixel, samples)");
}

std::string near_field_name(NearField near_field) { return near_field == NearField::Samples ? "samples" : "pixel"; }

hls::TableMapping parse_table_mapping(const std::string& name) {
  if (name == "r") return hls::TableMapping::Radius;
  if (name == "r2") return hls::TableMapping::RadiusSquared;
  if (name == "log_r2") return hls::TableMapping::LogRadiusSquared;
  throw InputError("unknown table mapping '" + name + "' (known: r, r2, log_r2)");
}

std::string table_mapping_name(hls::TableMapping mapping) {
  switch (mapping) {
    case hls::TableMapping::Radius: return "r";
    case hls::TableMapping::RadiusSquared: return "r2";
    case hls::TableMapping::LogRadiusSquared: return "log_r2";
  }
  return "?";
}

std::string strategy_name(SamplingStrategy strategy) {
  switch (strategy) {
    case SamplingStrategy::Auto: return "auto";
    case SamplingStrategy::Linear: return "linear";
    case SamplingStrategy::Random: return "random";
    case SamplingStrategy::Grid: return "grid";
    case SamplingStrategy::Normal: return "normal";
    case SamplingStrategy::GridNormal: return "grid+normal";
  }
  return "?";
}

std::vector<std::string> builtin_scene_names() {
  std::vector<std::string> names;
  for (const auto& [name, text] : builtin_scenes()) names.push_back(name);
  return names;
}

Scene parse_scene(const SceneSource& source) {
  const json& root = source.root;
  const std::string& where = source.where;
  const std::string& base_dir = source.base_dir;
  if (!root.is_object()) throw InputError(where + ": the scene must be a JSON object");
  require_known_keys(root, {"name", "mesh", "shape", "transform", "mm_per_unit", "material", "surface", "lights",
                            "camera", "algorithm", "background", "exposure"},
                     where);
  try {
    Scene scene;
    scene.name = root.value("name", std::filesystem::path(where).stem().string());
    if (root.contains("mesh") == root.contains("shape"))
      throw InputError(where + ": give exactly one of 'mesh' (a file) or 'shape' (built-in)");
    if (root.contains("mesh")) {
      std::filesystem::path mesh = root["mesh"].get<std::string>();
      if (mesh.is_relative() && !base_dir.empty()) mesh = std::filesystem::path(base_dir) / mesh;
      scene.mesh_path = mesh.string();
    } else {
      const json& shape = root["shape"];
      require_known_keys(shape, {"type", "size", "thickness", "resolution"}, where + ".shape");
      scene.shape.type = shape.at("type").get<std::string>();
      if (shape.contains("size")) scene.shape.size = number(shape["size"], where + ".shape.size");
      if (shape.contains("thickness")) scene.shape.thickness = number(shape["thickness"], where + ".shape.thickness");
      if (shape.contains("resolution")) scene.shape.resolution = integer(shape["resolution"], where + ".shape.resolution", 3, 4096);
    }
    if (root.contains("transform")) scene.transform = parse_transform(root["transform"], where + ".transform");
    if (root.contains("mm_per_unit")) scene.mm_per_unit = number(root["mm_per_unit"], where + ".mm_per_unit");
    if (!(scene.mm_per_unit > 0.0) || !std::isfinite(scene.mm_per_unit))
      throw InputError(where + ".mm_per_unit: must be finite and > 0");
    scene.material = material_from_json(root.value("material", json("marble")), where + ".material");
    if (root.contains("surface")) {
      const json& s = root["surface"];
      require_known_keys(s, {"diffuse", "specular", "shininess"}, where + ".surface");
      if (s.contains("diffuse")) scene.surface.diffuse = vec3(s["diffuse"], where + ".surface.diffuse");
      if (s.contains("specular")) scene.surface.specular = static_cast<float>(number(s["specular"], where + ".surface.specular"));
      if (s.contains("shininess")) scene.surface.shininess = static_cast<float>(number(s["shininess"], where + ".surface.shininess"));
    }
    if (!root.contains("lights") || !root["lights"].is_array())
      throw InputError(where + ".lights: expected an array of lights");
    if (root["lights"].size() > kMaxLights)
      throw InputError(where + ".lights: " + std::to_string(root["lights"].size()) + " lights, more than the limit of " +
                       std::to_string(kMaxLights));
    for (std::size_t i = 0; i < root["lights"].size(); ++i)
      scene.lights.push_back(parse_light(root["lights"][i], where + ".lights[" + std::to_string(i) + "]"));
    if (root.contains("camera")) scene.camera = parse_camera(root["camera"], where + ".camera");
    if (root.contains("algorithm")) scene.algorithm = parse_algorithm(root["algorithm"], where + ".algorithm");
    if (root.contains("background")) scene.background = vec3(root["background"], where + ".background");
    if (root.contains("exposure")) scene.exposure = static_cast<float>(number(root["exposure"], where + ".exposure"));
    scene.source_text = root.dump();
    return scene;
  } catch (const json::exception& e) {
    throw InputError(where + ": " + e.what());
  }
}

SceneSource read_scene_source(const std::string& name_or_path) {
  const auto& scenes = builtin_scenes();
  SceneSource source;
  std::string text;
  if (const auto it = scenes.find(name_or_path); it != scenes.end()) {
    source.where = "built-in scene '" + name_or_path + "'";
    text = it->second;
  } else {
    if (!std::ifstream(name_or_path)) {
      std::string names;
      for (const auto& [name, body] : scenes) names += (names.empty() ? "" : ", ") + name;
      throw InputError(name_or_path + ": no such scene file, and not a built-in scene (" + names + ")");
    }
    text = read_text_file(name_or_path, kMaxJsonFileBytes, "scene file");
    source.where = name_or_path;
    source.base_dir = std::filesystem::path(name_or_path).parent_path().string();
  }
  try {
    source.root = json::parse(text);
  } catch (const json::parse_error& e) {
    throw InputError(source.where + ": not valid JSON: " + e.what());
  }
  return source;
}

Scene load_scene(const std::string& name_or_path) { return parse_scene(read_scene_source(name_or_path)); }

json light_spec_json(const std::string& spec) {
  // "dir:dx,dy,dz[:r,g,b]" or "point:x,y,z[:r,g,b]"
  auto numbers = [&](const std::string& text) {
    std::vector<float> values;
    std::stringstream in(text);
    std::string item;
    while (std::getline(in, item, ',')) {
      try {
        std::size_t used = 0;
        values.push_back(std::stof(item, &used));
        if (used != item.size()) throw std::invalid_argument(item);
      } catch (const std::exception&) {
        throw InputError("--lights '" + spec + "': '" + item + "' is not a number");
      }
    }
    if (values.size() != 3) throw InputError("--lights '" + spec + "': expected three comma-separated numbers");
    return glm::vec3(values[0], values[1], values[2]);
  };
  const std::size_t colon = spec.find(':');
  if (colon == std::string::npos) throw InputError("--lights '" + spec + "': expected dir:dx,dy,dz or point:x,y,z");
  const std::string kind = spec.substr(0, colon);
  std::string rest = spec.substr(colon + 1);
  const std::size_t second = rest.find(':');
  json light = json::object();
  const glm::vec3 v = numbers(rest.substr(0, second));
  if (kind == "dir") light = {{"type", "directional"}, {"direction", {v.x, v.y, v.z}}};
  else if (kind == "point") light = {{"type", "point"}, {"position", {v.x, v.y, v.z}}};
  else throw InputError("--lights '" + spec + "': '" + kind + "' is not 'dir' or 'point'");
  if (second != std::string::npos) {
    const glm::vec3 c = numbers(rest.substr(second + 1));
    light["intensity"] = {c.x, c.y, c.z};
  }
  parse_light(light, "--lights '" + spec + "'");  // validates
  return light;
}

}  // namespace sss
