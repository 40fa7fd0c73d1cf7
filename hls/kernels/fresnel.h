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

// Ft = 1 - [F0 + (1 - F0) (1 - cos)^5] = (1 - F0) (1 - (1 - cos)^5), with cos clamped to [0, 1]
// so that back-facing and grazing directions transmit nothing and never a negative power.
// `one_minus_f0` is a constant in `format`; every intermediate is quantised to `format`.
template <class Num>
Num schlick_transmittance(const Num& cos_theta, const Num& one_minus_f0, const Format& format) {
  const Num one = constant<Num>(1.0, format), zero = constant<Num>(0.0, format);
  const Num c = min(max(cos_theta, zero), one);
  const Num m = quantize(one - c, format);
  const Num m2 = quantize(m * m, format);
  const Num m5 = quantize(quantize(m2 * m2, format) * m, format);
  return quantize(one_minus_f0 * quantize(one - m5, format), format);
}

}  // namespace hls
