// What the host shades per pixel beside the pipeline's subsurface term: the surface terms the
// paper adds to it (Fig. 5) - a Lambertian diffuse lobe and a Blinn-Phong specular lobe weighted
// by Schlick's Fresnel reflectance, from every light, with shadow rays - and, from the same rays,
// the irradiance the near field of the subsurface term needs (host/physics/near_field.h).
#pragma once

#include "host/scene/ray_scene.h"
#include "host/scene/scene.h"

#include <vector>

namespace sss {

struct PixelShading {
  std::vector<glm::vec3> surface;  // the surface terms' radiance
  // Eq. (3) at x_out: sum over the lights it sees of L * falloff * Ft(eta, cos theta) * cos theta
  // (per mm^2), the irradiance entering the material there.
  std::vector<glm::vec3> transmitted_irradiance;
};

PixelShading shade_pixels(const std::vector<PixelHit>& pixels, const Scene& scene, const RayScene& rays);

}  // namespace sss
