#include "host/scene/material.h"
#include "host/support/files.h"
#include "host/support/errors.h"

#include "host/support/install_paths.h"

#include <nlohmann/json.hpp>

#include <cmath>
#include <cstdlib>
#include <fstream>
#include <stdexcept>

namespace sss {

namespace {

nlohmann::json load_presets(const std::string& materials_path) {
  const std::string path = materials_path.empty() ? data_dir() + "/materials.json" : materials_path;
  const std::string text = read_text_file(path, kMaxJsonFileBytes, "materials file");
  try {
    return nlohmann::json::parse(text);
  } catch (const nlohmann::json::exception& e) {
    throw InputError(path + ": " + e.what());
  }
}

std::array<double, 3> rgb_field(const nlohmann::json& value, const std::string& where) {
  if (!value.is_array() || value.size() != 3)
    throw InputError(where + ": expected an array of three numbers (R, G, B)");
  std::array<double, 3> rgb{};
  for (int c = 0; c < 3; ++c) {
    if (!value[c].is_number()) throw InputError(where + ": expected a number");
    rgb[c] = value[c].get<double>();
  }
  return rgb;
}

}  // namespace

Material material_preset(const std::string& name, const std::string& materials_path) {
  const nlohmann::json presets = load_presets(materials_path);
  std::string key = name;
  if (presets.contains("aliases") && presets["aliases"].contains(key)) key = presets["aliases"][key];
  const nlohmann::json& table = presets.at("materials");
  if (!table.contains(key)) {
    std::string known;
    for (auto it = table.begin(); it != table.end(); ++it) known += (known.empty() ? "" : ", ") + it.key();
    throw InputError("unknown material preset '" + name + "' (known: " + known + ")");
  }
  const nlohmann::json& entry = table[key];
  Material material;
  material.name = key;
  material.sigma_s_prime = rgb_field(entry.at("sigma_s_prime"), key + ".sigma_s_prime");
  material.sigma_a = rgb_field(entry.at("sigma_a"), key + ".sigma_a");
  material.eta = entry.at("eta").get<double>();
  return material;
}

Material material_from_json(const nlohmann::json& value, const std::string& where) {
  Material material;
  if (value.is_string()) {
    material = material_preset(value.get<std::string>());
  } else if (value.is_object()) {
    if (value.contains("preset")) material = material_preset(value["preset"].get<std::string>());
    else material.name = "custom";
    if (value.contains("sigma_s_prime"))
      material.sigma_s_prime = rgb_field(value["sigma_s_prime"], where + ".sigma_s_prime");
    if (value.contains("sigma_a")) material.sigma_a = rgb_field(value["sigma_a"], where + ".sigma_a");
    if (value.contains("eta")) {
      if (!value["eta"].is_number()) throw InputError(where + ".eta: expected a number");
      material.eta = value["eta"].get<double>();
    }
    if (!value.contains("preset") && !(value.contains("sigma_s_prime") && value.contains("sigma_a")))
      throw InputError(where + ": give a preset name or both sigma_s_prime and sigma_a");
  } else {
    throw InputError(where + ": expected a preset name or an object");
  }
  validate_material(material, where);
  return material;
}

void validate_material(const Material& material, const std::string& where) {
  for (int c = 0; c < 3; ++c) {
    if (!std::isfinite(material.sigma_s_prime[c]) || material.sigma_s_prime[c] <= 0.0)
      throw InputError(where + ": sigma_s_prime must be finite and > 0");
    if (!std::isfinite(material.sigma_a[c]) || material.sigma_a[c] < 0.0)
      throw InputError(where + ": sigma_a must be finite and >= 0");
  }
  if (!std::isfinite(material.eta) || material.eta <= 0.0)
    throw InputError(where + ": eta must be finite and > 0");
}

}  // namespace sss
