// The accuracy yardstick: eqs. (1)-(3) in plain double precision with the analytic dipole Rd,
// every vertex as a sample, no threshold and no capacity. Deliberately independent of the HLS
// kernels (its own Fresnel and loops), so that it can catch a bug in them.
#pragma once

#include "host/frame.h"

namespace sss {

SubsurfaceResult reference_subsurface(const FrameInputs& frame);

// Eq. (3): the irradiance E entering at each sample from the lights it sees (per mm^2).
std::vector<glm::dvec3> reference_irradiance(const Scene& scene, const SampledSurface& surface);

// Schlick transmittance 1 - F(cos), F = F0 + (1 - F0)(1 - cos)^5, F0 = ((eta-1)/(eta+1))^2;
// zero for cos <= 0.
double reference_fresnel_transmittance(double eta, double cos_theta);

}  // namespace sss
