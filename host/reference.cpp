#include "host/reference.h"

#include "hls/kernels/records.h"
#include "host/parallel.h"

#include <chrono>
#include <cmath>
#include <numbers>

namespace sss {

double reference_fresnel_transmittance(double eta, double cos_theta) {
  if (!(cos_theta > 0.0)) return 0.0;
  const double f0 = std::pow((eta - 1.0) / (eta + 1.0), 2.0);
  return 1.0 - (f0 + (1.0 - f0) * std::pow(1.0 - std::min(cos_theta, 1.0), 5.0));
}

std::vector<glm::dvec3> reference_irradiance(const Scene& scene, const SampledSurface& surface) {
  const std::size_t n = surface.samples.positions.size();
  const int words = hls::visibility_words(static_cast<int>(scene.lights.size()));
  const double mm2 = scene.mm_per_unit * scene.mm_per_unit;
  std::vector<glm::dvec3> irradiance(n, glm::dvec3(0.0));
  for (std::size_t i = 0; i < n; ++i) {
    const glm::dvec3 x = surface.samples.positions[i];
    const glm::dvec3 normal = surface.samples.normals[i];
    for (std::size_t l = 0; l < scene.lights.size(); ++l) {
      if (!((surface.visibility[i * words + l / 32] >> (l % 32)) & 1u)) continue;
      const Light& light = scene.lights[l];
      glm::dvec3 towards = -glm::dvec3(light.direction);
      double falloff = 1.0;
      if (light.type == Light::Type::Point) {
        const glm::dvec3 d = glm::dvec3(light.position) - x;
        const double d2 = glm::dot(d, d);
        towards = d / std::sqrt(d2);
        falloff = 1.0 / (d2 * mm2);  // intensity / distance^2, distance in mm
      }
      const double cos_theta = glm::dot(normal, towards);
      irradiance[i] += glm::dvec3(light.intensity) * (reference_fresnel_transmittance(scene.material.eta, cos_theta) *
                                                      std::max(cos_theta, 0.0) * falloff);
    }
  }
  return irradiance;
}

SubsurfaceResult reference_subsurface(const FrameInputs& frame) {
  const Scene& scene = frame.scene;
  SubsurfaceResult result;
  auto t0 = std::chrono::steady_clock::now();
  const SampledSurface surface =
      sample_surface(frame, all_vertices(frame.mesh, scene.algorithm.stl_capacity, scene.algorithm.seed));
  const std::size_t n = surface.samples.positions.size();
  const double mm2 = scene.mm_per_unit * scene.mm_per_unit;

  // Eq. (3) for each sample, times its area in mm^2: the power entering at x_in.
  std::vector<glm::dvec3> flux = reference_irradiance(scene, surface);
  for (std::size_t i = 0; i < n; ++i) flux[i] *= surface.samples.areas[i] * mm2;
  result.pass1_ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();

  // Eqs. (2) and (1) for each pixel, with the analytic Rd.
  t0 = std::chrono::steady_clock::now();
  const std::array<DipoleChannel, 3> channels = dipole_channels(scene.material);
  result.radiance.resize(frame.pixels.size());
  Progress progress("reference pass 2", frame.pixels.size());
  parallel_for(frame.pixels.size(), 64, [&](std::size_t begin, std::size_t end) {
    for (std::size_t p = begin; p < end; ++p) {
      const glm::dvec3 x_out = frame.pixels[p].position;
      glm::dvec3 b(0.0);
      for (std::size_t i = 0; i < n; ++i) {
        if (flux[i] == glm::dvec3(0.0)) continue;
        const double r_mm = glm::length(x_out - glm::dvec3(surface.samples.positions[i])) * scene.mm_per_unit;
        for (int c = 0; c < 3; ++c) b[c] += flux[i][c] * dipole_rd(channels[c], r_mm);
      }
      const double cos_phi = glm::dot(glm::dvec3(frame.pixels[p].normal), glm::dvec3(frame.pixels[p].view));
      result.radiance[p] = glm::vec3(b * (reference_fresnel_transmittance(scene.material.eta, cos_phi) / std::numbers::pi));
    }
  }, &progress);
  result.pass2_ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  result.stl_count = static_cast<int>(n);
  result.asl_count = static_cast<int>(n);
  result.virtual_points = surface.samples.virtual_points;
  result.sampling = surface.samples.strategy;
  return result;
}

}  // namespace sss
