// The near field of the subsurface term, which the Rd table leaves out (host/physics/dipole.h
// far_field_rd): Rd w with w = e^(-r^2 / 2 R^2), integrated against the irradiance of the surface
// the pixels see around x_out.
#pragma once

#include "host/scene/ray_scene.h"
#include "host/scene/scene.h"

#include <array>
#include <vector>

namespace sss {

// L_near(x_out) = Ft(eta, cos phi) / pi * R_near * sum_p E_p K(|x_out - x_p|) A_p / sum_p K A_p,
// per channel, over the pixels p of x_out's screen neighbourhood within 3 R of it in space (past
// 6 pixels a side subsampled, each tap standing for its block of pixels):
// K = Rd w is the near field's kernel, A_p the surface area pixel p covers (its distance squared
// over the cosine of its view angle), E_p its transmitted irradiance, R_near = the integral of K
// over a plane (near_field_reflectance). Normalised by sum_p K A_p, it is exact where E is
// constant (the lit slab) whatever the pixels' density, and where E changes within R (a shadow's
// edge, the terminator of a curved surface) it weighs E as the surface integral does instead of
// taking E(x_out) for all of it. Surface the camera does not see (behind a silhouette, in a
// crease's far wall) counts at the weighted mean of what it does see.
std::vector<glm::vec3> near_field_radiance(const std::vector<PixelHit>& pixels,
                                           const std::vector<glm::vec3>& transmitted_irradiance, const Scene& scene,
                                           double near_radius_mm, const std::array<double, 3>& near_reflectance);

}  // namespace sss
