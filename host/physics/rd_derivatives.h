// The dipole's Rd(r) with its first three derivatives in r, and bounds of Rd and of its third
// derivatives over [r, infinity): what the reference needs to expand eq. (2) to second order
// about a part's centre and to bound the remainder (host/physics/reference.cpp).
#pragma once

#include "host/physics/dipole.h"

#include <vector>

namespace sss {

// f(r) = Rd(r) (Jensen 2001 eq. (4), as dipole_rd) and d^k f / dr^k for k = 1, 2, 3, by Taylor
// arithmetic through d = sqrt(r^2 + z^2), exp(-sigma_tr d) and d^-3.
struct RdJet {
  double f = 0.0, d1 = 0.0, d2 = 0.0, d3 = 0.0;
};
RdJet dipole_rd_jet(const DipoleChannel& channel, double r_mm);

// For a radial function f(|v|) in 3-D, the third derivative along a unit vector h at distance r
// is f''' a^3 + 3 k (a - a^3), a = cos(h, v), k = (f'' - f'/r) / r: at most |f'''| + (2/sqrt 3) |k|.
double third_derivative_bound(const RdJet& jet, double r_mm);

// Non-increasing upper envelopes over [0, r_max]: value(r) >= Rd(s) and third(r) >=
// third_derivative_bound(s) for every s >= r (s <= r_max), sampled densely in log r and widened by a
// margin for what falls between the samples.
class RdEnvelope {
 public:
  RdEnvelope(const DipoleChannel& channel, double r_max_mm);
  double value(double r_mm) const { return value_[bin(r_mm)]; }
  double third(double r_mm) const { return third_[bin(r_mm)]; }

 private:
  std::size_t bin(double r_mm) const;
  double r0_;
  std::vector<double> value_, third_;
};

}  // namespace sss
