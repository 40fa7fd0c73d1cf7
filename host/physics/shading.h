// What the host shades per pixel beside the pipeline's subsurface term: the surface terms the
// paper adds to it (Fig. 5) - a Lambertian diffuse lobe and a Blinn-Phong specular lobe weighted
// by Schlick's Fresnel reflectance, from every light, with shadow rays - and, from the same rays,
// the near field of the subsurface term (host/physics/dipole.h far_field_rd).
#pragma once

#include "host/scene/ray_scene.h"
#include "host/scene/scene.h"

#include <array>
#include <vector>

namespace sss {

struct PixelShading {
  std::vector<glm::vec3> surface;  // the surface terms' radiance
  // Eq. (3) at x_out: sum over the lights it sees of L * falloff * Ft(eta, cos theta) * cos theta
  // (per mm^2), the irradiance entering the material there.
  std::vector<glm::vec3> transmitted_irradiance;
};

PixelShading shade_pixels(const std::vector<PixelHit>& pixels, const Scene& scene, const RayScene& rays);

// The near field's radiance at each pixel: L = Ft(eta, cos phi) / pi * E(x_out) * R_near, with
// R_near = near_field_reflectance per channel, E the pixel's transmitted irradiance. It stands for
// the integral of E(x_in) Rd w over the surface around x_out, exact where E is constant over the
// near radius on a plane (the lit slab), and the pixel's E carries the detail of the irradiance
// finer than the samples' spacing.
std::vector<glm::vec3> near_field_radiance(const std::vector<PixelHit>& pixels, const std::vector<glm::vec3>& transmitted_irradiance,
                                           const Scene& scene, const std::array<double, 3>& near_reflectance);

}  // namespace sss
