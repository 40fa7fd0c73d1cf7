// The accuracy yardstick: eqs. (1)-(3) in plain double precision with the analytic dipole Rd, the
// surface integral of eq. (2) converged independently of the mesh's vertices and of the STL: the
// irradiance at the reference's own resolution (host/physics/surface_patches.h), the integral refined
// hierarchically until its bound is below scene.algorithm.reference_tolerance of B in every pixel
// and channel. No threshold, no capacity, no table. Deliberately independent of the HLS kernels
// (its own Fresnel and loops), so that it can catch a bug in them.
#pragma once

#include "host/scene/frame.h"

namespace sss {

// Also fills radiance_error (the estimated error bound of each pixel's L_sss) and `reference`
// (its resolution, work and estimated error, for report.json).
SubsurfaceResult reference_subsurface(const PreparedFrame& frame);

// Eq. (3): the irradiance E entering at each STL sample, each light's weighted by the fraction
// of the sample's area it reaches (per mm^2).
std::vector<glm::dvec3> reference_irradiance(const Scene& scene, const SampledSurface& surface);

// Schlick transmittance 1 - F(cos), F = F0 + (1 - F0)(1 - cos)^5, F0 = ((eta-1)/(eta+1))^2;
// zero for cos <= 0.
double reference_fresnel_transmittance(double eta, double cos_theta);

}  // namespace sss
