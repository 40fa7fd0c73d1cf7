// Homogeneous translucent material: reduced scattering and absorption coefficients per RGB
// channel in mm^-1 (as measured by Jensen et al. 2001) and the relative index of refraction.
#pragma once

#include <nlohmann/json_fwd.hpp>

#include <array>
#include <string>

namespace sss {

struct Material {
  std::string name;
  std::array<double, 3> sigma_s_prime{};  // mm^-1
  std::array<double, 3> sigma_a{};        // mm^-1
  double eta = 1.3;
};

// The measured presets of data/materials.json (or `materials_path` when given).
Material material_preset(const std::string& name, const std::string& materials_path = "");

// A preset name (string) or an object {"preset"?, "sigma_s_prime", "sigma_a", "eta"}; explicit
// fields override the preset's. Throws std::runtime_error naming `where` and the bad field.
Material material_from_json(const nlohmann::json& value, const std::string& where);

// Finite, sigma_s' > 0, sigma_a >= 0, eta > 0; throws std::runtime_error naming `where`.
void validate_material(const Material& material, const std::string& where);

}  // namespace sss
