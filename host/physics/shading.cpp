#include "host/physics/shading.h"

#include "host/physics/fresnel.h"
#include "host/support/parallel.h"

#include <algorithm>
#include <cmath>
#include <numbers>

namespace sss {

PixelShading shade_pixels(const std::vector<PixelHit>& pixels, const Scene& scene, const RayScene& rays) {
  const float f0 = normal_incidence_reflectance(scene.material.eta);
  const float inv_pi = std::numbers::inv_pi_v<float>;
  const float specular_norm = (scene.surface.shininess + 2.0f) * 0.5f * inv_pi;  // normalised Blinn-Phong
  const float per_mm2 = static_cast<float>(1.0 / (scene.mm_per_unit * scene.mm_per_unit));
  PixelShading shading;
  shading.surface.assign(pixels.size(), glm::vec3(0.0f));
  shading.transmitted_irradiance.assign(pixels.size(), glm::vec3(0.0f));
  parallel_for(pixels.size(), 256, [&](std::size_t begin, std::size_t end) {
    for (std::size_t p = begin; p < end; ++p) {
      const PixelHit& hit = pixels[p];
      for (const Light& light : scene.lights) {
        glm::vec3 towards = -light.direction;
        glm::vec3 irradiance = light.intensity;
        if (light.type == Light::Type::Point) {
          const glm::vec3 d = light.position - hit.position;
          const float d2 = glm::dot(d, d);
          if (!(d2 > 0.0f)) continue;
          towards = d / std::sqrt(d2);
          irradiance *= per_mm2 / d2;
        }
        const float cos_light = glm::dot(hit.normal, towards);
        if (!(cos_light > 0.0f) || !rays.light_visible(hit.position, hit.normal, light)) continue;
        const glm::vec3 half = glm::normalize(towards + hit.view);
        const float cos_half = std::max(glm::dot(hit.normal, half), 0.0f);
        const float fresnel = schlick(f0, glm::dot(half, hit.view));
        const float specular = scene.surface.specular * fresnel * specular_norm * std::pow(cos_half, scene.surface.shininess);
        shading.surface[p] += irradiance * cos_light * (scene.surface.diffuse * inv_pi + glm::vec3(specular));
        shading.transmitted_irradiance[p] += irradiance * (cos_light * (1.0f - schlick(f0, cos_light)));
      }
    }
  });
  return shading;
}

}  // namespace sss
