#include "host/kernel_pipeline.h"

#include <algorithm>
#include <limits>

namespace sss {

KernelScales kernel_scales(const FrameInputs& frame, const SampleSet& samples, const RdTable& table,
                           const hls::Format& entry_format) {
  const Scene& scene = frame.scene;
  KernelScales k;
  glm::dvec3 lo(std::numeric_limits<double>::max()), hi(-std::numeric_limits<double>::max());
  for (glm::vec3 p : frame.mesh.positions) lo = glm::min(lo, glm::dvec3(p)), hi = glm::max(hi, glm::dvec3(p));
  k.center = 0.5 * (lo + hi);
  const glm::dvec3 extent = hi - lo;
  k.half_extent = std::max(0.5 * std::max(extent.x, std::max(extent.y, extent.z)), 1e-30);
  k.length_mm = k.half_extent * scene.mm_per_unit;

  // No sample can receive more than the sum over lights of the brightest channel, at normal
  // incidence, at the light's distance from the nearest sample.
  double bound = 0.0;
  for (const Light& light : scene.lights) {
    const double brightest = std::max(light.intensity.r, std::max(light.intensity.g, light.intensity.b));
    if (light.type == Light::Type::Directional) {
      bound += brightest;
      continue;
    }
    double nearest = std::numeric_limits<double>::max();
    for (glm::vec3 p : samples.positions) nearest = std::min(nearest, glm::length(glm::dvec3(light.position) - glm::dvec3(p)));
    const double nearest_mm = std::max(nearest * scene.mm_per_unit, 1e-6 * k.length_mm);
    bound += brightest / (nearest_mm * nearest_mm);
  }
  k.irradiance_scale = bound > 0.0 ? bound : 1.0;

  double total_area = 0.0;
  for (double a : samples.areas) total_area += a;
  k.mean_area_mm2 = std::max(total_area * scene.mm_per_unit * scene.mm_per_unit / std::max<std::size_t>(samples.areas.size(), 1),
                             1e-300);

  // Each channel's table words span [0, the entry format's largest value].
  for (int c = 0; c < 3; ++c) {
    double largest = 0.0;
    for (const auto& e : table.entries) largest = std::max(largest, e[c] * k.mean_area_mm2);
    k.table_scale[c] = largest > 0.0 ? largest / entry_format.max_value() : 1.0;
  }
  double reflectance = 0.0;
  for (const DipoleChannel& channel : dipole_channels(scene.material))
    reflectance = std::max(reflectance, dipole_reflectance_within(channel, table.r_max_mm));
  k.reflectance_bound = reflectance > 0.0 ? reflectance : 1.0;
  // L_sss = E_scale * table_scale / pi * Ft * B' and the kernel outputs
  // L' = B' * (table_scale / reflectance_bound) * Ft, so L' <= about 1 on any surface.
  k.radiance_scale = k.irradiance_scale * k.reflectance_bound / std::numbers::pi;
  return k;
}

}  // namespace sss
