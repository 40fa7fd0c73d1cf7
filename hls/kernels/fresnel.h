// Schlick's approximation of the Fresnel reflectance (Schlick 1994), as the paper uses it for
// Ft(eta, w) = 1 - F in eqs. (1) and (3), with cos taken from the dot product N . w.
#pragma once

#include "hls/numeric.h"

namespace hls {

// F0 = ((eta - 1) / (eta + 1))^2: reflectance at normal incidence. A host-side constant.
inline double schlick_f0(double eta) {
  const double q = (eta - 1.0) / (eta + 1.0);
  return q * q;
}

// Ft = 1 - [F0 + (1 - F0) (1 - cos)^5], with cos clamped to [0, 1] so that back-facing and
// grazing directions give Ft = 1 - 1 = 0 transmittance at cos = 0 and never a negative power.
template <class Num>
Num schlick_transmittance(Num cos_theta, Num f0) {
  const Num one(1.0f);
  const Num c = min(max(cos_theta, Num(0.0f)), one);
  const Num m = one - c;
  const Num m2 = m * m;
  const Num m5 = m2 * m2 * m;
  return (one - f0) * (one - m5);
}

}  // namespace hls
