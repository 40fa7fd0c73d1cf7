#include "host/physics/rd_derivatives.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <numbers>

namespace sss {
namespace {

// A function of r and its first three derivatives at one r.
struct Jet {
  double v0, v1, v2, v3;
};

Jet operator*(const Jet& f, const Jet& g) {  // Leibniz
  return {f.v0 * g.v0, f.v1 * g.v0 + f.v0 * g.v1, f.v2 * g.v0 + 2.0 * f.v1 * g.v1 + f.v0 * g.v2,
          f.v3 * g.v0 + 3.0 * f.v2 * g.v1 + 3.0 * f.v1 * g.v2 + f.v0 * g.v3};
}

// h(g(r)) from h and its derivatives at g(r) (Faa di Bruno).
Jet compose(double h0, double h1, double h2, double h3, const Jet& g) {
  return {h0, h1 * g.v1, h2 * g.v1 * g.v1 + h1 * g.v2, h3 * g.v1 * g.v1 * g.v1 + 3.0 * h2 * g.v1 * g.v2 + h1 * g.v3};
}

// One pole: z (sigma_tr d + 1) e^(-sigma_tr d) / d^3 with d = sqrt(r^2 + z^2).
Jet pole(double z, double sigma_tr, double r) {
  const Jet d2{r * r + z * z, 2.0 * r, 2.0, 0.0};
  const double d = std::sqrt(d2.v0);
  const Jet dj = compose(d, 0.5 / d, -0.25 / (d * d * d), 0.375 / (d * d * d * d * d), d2);
  const Jet linear{z * (sigma_tr * dj.v0 + 1.0), z * sigma_tr * dj.v1, z * sigma_tr * dj.v2, z * sigma_tr * dj.v3};
  const double e = std::exp(-sigma_tr * d);
  const Jet decay = compose(e, -sigma_tr * e, sigma_tr * sigma_tr * e, -sigma_tr * sigma_tr * sigma_tr * e, dj);
  const double inverse = 1.0 / d;
  const double i3 = inverse * inverse * inverse;
  const Jet cube = compose(i3, -3.0 * i3 * inverse, 12.0 * i3 * inverse * inverse, -60.0 * i3 * inverse * inverse * inverse, dj);
  return linear * decay * cube;
}

constexpr int kBinsPerOctave = 32;
constexpr double kMargin = 1.05;

}  // namespace

RdJet dipole_rd_jet(const DipoleChannel& channel, double r_mm) {
  const Jet real = pole(channel.z_r, channel.sigma_tr, r_mm), image = pole(channel.z_v, channel.sigma_tr, r_mm);
  const double k = channel.alpha_prime / (4.0 * std::numbers::pi);
  return {k * (real.v0 + image.v0), k * (real.v1 + image.v1), k * (real.v2 + image.v2), k * (real.v3 + image.v3)};
}

double third_derivative_bound(const RdJet& jet, double r_mm) {
  // k -> 0 as r -> 0 (f is even in r); below 1e-6 of the jet's scale the quotient only cancels.
  const double k = r_mm > 1e-9 ? (jet.d2 - jet.d1 / r_mm) / r_mm : 0.0;
  return std::abs(jet.d3) + 2.0 / std::sqrt(3.0) * std::abs(k);
}

RdEnvelope::RdEnvelope(const DipoleChannel& channel, double r_max_mm) {
  r0_ = 1e-4 * channel.z_r;
  const int octaves = static_cast<int>(std::ceil(std::log2(std::max(r_max_mm, 2.0 * r0_) / r0_))) + 1;
  const std::size_t bins = static_cast<std::size_t>(octaves) * kBinsPerOctave + 1;
  // Bin 0 is [0, r0); bin i >= 1 starts at r0 2^((i-1)/bins per octave). Four samples per bin.
  value_.assign(bins, 0.0);
  third_.assign(bins, 0.0);
  auto start = [&](std::size_t i) { return i == 0 ? 0.0 : r0_ * std::exp2(double(i - 1) / kBinsPerOctave); };
  for (std::size_t i = 0; i < bins; ++i) {
    const double a = start(i), b = i + 1 < bins ? start(i + 1) : a;
    for (int s = 0; s <= 4; ++s) {
      const double r = a + (b - a) * s / 4.0;
      const RdJet jet = dipole_rd_jet(channel, r);
      value_[i] = std::max(value_[i], jet.f);
      third_[i] = std::max(third_[i], third_derivative_bound(jet, r));
    }
  }
  for (std::size_t i = bins - 1; i-- > 0;) {
    value_[i] = std::max(value_[i], value_[i + 1]);
    third_[i] = std::max(third_[i], third_[i + 1]);
  }
  for (double& v : value_) v *= kMargin;
  for (double& v : third_) v *= kMargin;
}

std::size_t RdEnvelope::bin(double r_mm) const {
  if (!(r_mm >= r0_)) return 0;
  // log2 by exponent and mantissa: r / r0 = m 2^e with 2m in [1, 2); the mantissa's bin by a
  // binary search of the bin edges 2^(i / bins per octave), cheaper than std::log2.
  static const std::array<double, kBinsPerOctave> edges = [] {
    std::array<double, kBinsPerOctave> e{};
    for (int i = 0; i < kBinsPerOctave; ++i) e[i] = std::exp2(double(i) / kBinsPerOctave);
    return e;
  }();
  int exponent = 0;
  const double mantissa = 2.0 * std::frexp(r_mm / r0_, &exponent);
  const auto within = std::upper_bound(edges.begin(), edges.end(), mantissa) - edges.begin() - 1;
  const double position = double(exponent - 1) * kBinsPerOctave + double(within) + 1.0;
  return static_cast<std::size_t>(std::min(position, static_cast<double>(value_.size() - 1)));
}

}  // namespace sss
