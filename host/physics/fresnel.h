// Schlick's Fresnel reflectance in float, as the host's per-pixel shading computes it (the
// kernels' own fixed/float version is hls/kernels/fresnel.h).
#pragma once

#include <algorithm>
#include <cmath>

namespace sss {

// F0 + (1 - F0)(1 - cos)^5
inline float schlick(float f0, float cos_theta) {
  return f0 + (1.0f - f0) * std::pow(1.0f - std::max(cos_theta, 0.0f), 5.0f);
}

// F0 = ((eta - 1) / (eta + 1))^2
inline float normal_incidence_reflectance(double eta_double) {
  const float eta = static_cast<float>(eta_double);
  return ((eta - 1.0f) / (eta + 1.0f)) * ((eta - 1.0f) / (eta + 1.0f));
}

}  // namespace sss
