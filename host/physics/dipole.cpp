#include "host/physics/dipole.h"
#include "host/support/errors.h"

#include "host/support/parallel.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <numbers>
#include <optional>
#include <stdexcept>
#include <string>
#include <tuple>

#include <xsimd/xsimd.hpp>

namespace sss {

double diffuse_fresnel_reflectance(double eta) {
  if (eta >= 1.0) return -1.440 / (eta * eta) + 0.710 / eta + 0.668 + 0.0636 * eta;
  return -0.4399 + 0.7099 / eta - 0.3319 / (eta * eta) + 0.0636 / (eta * eta * eta);
}

DipoleChannel dipole_channel(double sigma_s_prime, double sigma_a, double eta) {
  DipoleChannel c{};
  c.sigma_t_prime = sigma_s_prime + sigma_a;
  c.alpha_prime = sigma_s_prime / c.sigma_t_prime;
  c.sigma_tr = std::sqrt(3.0 * sigma_a * c.sigma_t_prime);
  c.fdr = diffuse_fresnel_reflectance(eta);
  c.a = (1.0 + c.fdr) / (1.0 - c.fdr);
  c.z_r = 1.0 / c.sigma_t_prime;
  c.z_v = c.z_r * (1.0 + 4.0 * c.a / 3.0);
  return c;
}

std::array<DipoleChannel, 3> dipole_channels(const Material& material) {
  std::array<DipoleChannel, 3> channels{};
  for (int c = 0; c < 3; ++c)
    channels[c] = dipole_channel(material.sigma_s_prime[c], material.sigma_a[c], material.eta);
  return channels;
}

namespace {

// The cumulative integral of one pole, see dipole_reflectance_within.
double pole_within(double z, double sigma_tr, double radius_mm) {
  const double d = std::sqrt(radius_mm * radius_mm + z * z);
  // At R = infinity the second term vanishes even for sigma_tr = 0 (albedo 1), where the
  // expression would evaluate exp(-0 * inf) = NaN.
  const double outside = std::isinf(d) ? 0.0 : z * std::exp(-sigma_tr * d) / d;
  return std::exp(-sigma_tr * z) - outside;
}

// Gauss-Legendre rules on [-1, 1] with 1 to 8 nodes: the nodes by Newton's method on the
// Legendre polynomial P_n (three-term recurrence), the weights 2 / ((1 - x^2) P_n'(x)^2).
constexpr int kMaxGaussNodes = 8;
struct GaussRule {
  int size = 0;
  std::array<double, kMaxGaussNodes> nodes{}, weights{};
};
GaussRule gauss_legendre(int n) {
  GaussRule rule;
  rule.size = n;
  for (int i = 0; i < n; ++i) {
    double x = std::cos(std::numbers::pi * (i + 0.75) / (n + 0.5)), derivative = 1.0;
    for (int iteration = 0; iteration < 100; ++iteration) {
      double p0 = 1.0, p1 = x;
      for (int k = 2; k <= n; ++k) std::tie(p0, p1) = std::pair(p1, ((2.0 * k - 1.0) * x * p1 - (k - 1.0) * p0) / k);
      const double p = n == 1 ? x : p1, previous = n == 1 ? 1.0 : p0;
      derivative = n * (x * p - previous) / (x * x - 1.0);
      const double step = p / derivative;
      x -= step;
      if (std::abs(step) < 1e-16) break;
    }
    rule.nodes[n - 1 - i] = x;
    rule.weights[n - 1 - i] = 2.0 / ((1.0 - x * x) * derivative * derivative);
  }
  return rule;
}
const std::array<GaussRule, kMaxGaussNodes + 1>& gauss_rules() {
  static const std::array<GaussRule, kMaxGaussNodes + 1> rules = [] {
    std::array<GaussRule, kMaxGaussNodes + 1> r{};
    for (int n = 1; n <= kMaxGaussNodes; ++n) r[n] = gauss_legendre(n);
    return r;
  }();
  return rules;
}

// The three channels' values of one function at one r.
using Channels = std::array<double, 3>;
void add_weighted(double& sum, double weight, double value) { sum += weight * value; }
void add_weighted(Channels& sum, double weight, const Channels& value) {
  for (int c = 0; c < 3; ++c) sum[c] += weight * value[c];
}

// Integral of g(r) over [r0, r1] by Gauss-Legendre over pieces no longer than `piece_length(r)`
// at their start: 8 nodes on a whole piece, and on a shorter one (an Rd table's bin is often a
// small part of a piece) as many as keep 8 nodes' accuracy on it, at least 3 (an n-node rule's
// error falls as (length / piece)^2n). Value is double, or Channels for three integrands on the
// same nodes.
template <class Value, class Length, class Integrand>
Value integrate_pieces(double r0, double r1, const Length& piece_length, const Integrand& g) {
  Value sum{};
  for (double a = r0; a < r1;) {
    const double length = piece_length(a);
    const double b = std::min(r1, a + length);
    const int nodes = std::clamp(static_cast<int>(std::ceil(kMaxGaussNodes * (b - a) / length)), 3, kMaxGaussNodes);
    const GaussRule& rule = gauss_rules()[nodes];
    for (int k = 0; k < rule.size; ++k) {
      const double r = 0.5 * (a + b) + 0.5 * (b - a) * rule.nodes[k];
      add_weighted(sum, rule.weights[k] * 0.5 * (b - a), g(r));
    }
    if (!(b > a)) break;  // r1 - a below the resolution of a
    a = b;
  }
  return sum;
}

// Pieces that 8 nodes resolve: no longer than a quarter of z_r (the width of Rd's peak at r = 0)
// or of r, and, with a footprint, than half its sigma (the Gaussian's width).
double resolving_piece(const DipoleChannel& channel, double sigma_mm, double r) {
  return std::min(sigma_mm > 0.0 ? 0.5 * sigma_mm : INFINITY, 0.25 * std::max(channel.z_r, r));
}

// The ripple point samples `spacing` apart leave through Rd (footprint_sigma_for_spacing).
double point_ripple(const DipoleChannel& channel, double spacing_mm) {
  return 4.0 * dipole_transfer(channel, 2.0 * std::numbers::pi / spacing_mm) / dipole_transfer(channel, 0.0);
}

// Integral of 2 pi r Rd(r) (or Rd_sigma; of the far field beyond a near radius) over [r0, r1].
double annulus_reflectance(const DipoleChannel& channel, double sigma_mm, double near_radius_mm, double r0, double r1) {
  auto length = [&](double r) { return resolving_piece(channel, sigma_mm, r); };
  return integrate_pieces<double>(r0, r1, length, [&](double r) {
    return 2.0 * std::numbers::pi * r *
           (sigma_mm > 0.0 ? footprint_rd(channel, sigma_mm, r, near_radius_mm) : far_field_rd(channel, near_radius_mm, r));
  });
}

// With a footprint no wider than half of every channel's z_r, resolving_piece is half the sigma
// for every channel and r: the three channels' integrals share their nodes.
bool channels_share_pieces(const std::array<DipoleChannel, 3>& channels, double sigma_mm) {
  if (!(sigma_mm > 0.0)) return false;
  for (const DipoleChannel& channel : channels)
    if (0.5 * sigma_mm > 0.25 * channel.z_r) return false;
  return true;
}

// The factors of scaled_bessel_i0's two series, computed once: each term follows from the one
// before by a product (the Rd table's footprint evaluates I0 for every pair of nodes, and a
// division a term was most of its time).
constexpr double kBesselAsymptoticFrom = 20.0;  // x from which e^-x I0(x) takes the asymptotic series
struct BesselFactors {
  std::array<double, 60> power{};        // 1 / k^2: the power series' term k over term k - 1, per x^2/4
  std::array<double, 30> asymptotic{};   // (2k - 1)^2 / (8k): the asymptotic series' term k over term k - 1, per 1/x
  std::array<double, 30> coefficient{};  // ((2k - 1)!!)^2 / (k! 8^k): its coefficient of x^-k
};
const BesselFactors& bessel_factors() {
  static const BesselFactors factors = [] {
    BesselFactors f;
    f.coefficient[0] = 1.0;
    for (int k = 1; k < 60; ++k) f.power[k] = 1.0 / (double(k) * k);
    for (int k = 1; k < 30; ++k) {
      f.asymptotic[k] = (2.0 * k - 1.0) * (2.0 * k - 1.0) / (8.0 * k);
      f.coefficient[k] = f.coefficient[k - 1] * f.asymptotic[k];
    }
    return f;
  }();
  return factors;
}

// Rd (its far field) of the three channels at the 8 Gauss-Legendre nodes of each piece [j h, (j + 1) h] of a
// lattice of pieces h = sigma / 2 long (what resolving_piece gives when channels_share_pieces),
// from r = 0 to beyond `r_max_mm` + 8 sigma: the footprint's inner integrals all take their nodes
// from it, so that Rd is evaluated once per node rather than once per node and table bin. With
// each node rho, the powers of it that the footprint's Bessel factor takes.
struct RdLattice {
  using Nodes = std::array<double, kMaxGaussNodes>;  // a piece's nodes, as vectors
  double piece = 0.0;
  std::vector<std::array<Channels, kMaxGaussNodes>> rd;  // [piece][node], rho * Rd / sigma^2
  std::vector<Nodes> rho, inverse, inverse_sqrt;          // [piece][node]: rho, 1 / rho, rho^-1/2
};
// The lattice's pieces, not yet filled in.
RdLattice empty_rd_lattice(double sigma_mm, double r_max_mm) {
  RdLattice lattice;
  lattice.piece = 0.5 * sigma_mm;
  const std::size_t pieces = static_cast<std::size_t>(std::ceil((r_max_mm + 8.0 * sigma_mm) / lattice.piece)) + 1;
  lattice.rd.resize(pieces);
  for (std::vector<RdLattice::Nodes>* v : {&lattice.rho, &lattice.inverse, &lattice.inverse_sqrt}) v->resize(pieces);
  return lattice;
}
// Piece j's nodes.
void fill_rd_lattice_piece(RdLattice& lattice, const std::array<DipoleChannel, 3>& channels, double sigma_mm,
                           double near_radius_mm, std::size_t j) {
  const GaussRule& rule = gauss_rules()[kMaxGaussNodes];
  for (int k = 0; k < kMaxGaussNodes; ++k) {
    const double rho = (j + 0.5 + 0.5 * rule.nodes[k]) * lattice.piece;
    lattice.rho[j][k] = rho, lattice.inverse[j][k] = 1.0 / rho, lattice.inverse_sqrt[j][k] = 1.0 / std::sqrt(rho);
    for (int c = 0; c < 3; ++c) lattice.rd[j][k][c] = far_field_rd(channels[c], near_radius_mm, rho) * rho / (sigma_mm * sigma_mm);
  }
}

// annulus_reflectance of the three channels on shared nodes (channels_share_pieces): the
// footprint's inner integral over the lattice's pieces that meet [r - 8 sigma, r + 8 sigma] (the
// Gaussian is below e^-32 of its peak beyond), its Gaussian and Bessel factors evaluated once for
// the three channels, and without an exp, a division or a square root per node where x = r rho /
// sigma^2 takes the asymptotic series (all but r within a few sigma of 0):
//  * the Gaussian e^(-(r - rho)^2 / (2 sigma^2)) at a node from the one a piece before by a ratio
//    (rho moves by h), the ratio from the one before by e^(-h^2 / sigma^2);
//  * e^-x I0(x) = (2 pi x)^-1/2 P(1/x), (2 pi x)^-1/2 = sigma (2 pi r)^-1/2 rho^-1/2 and 1/x =
//    sigma^2 / r * 1/rho from the lattice's powers of rho, P by Horner through as many terms as
//    the window's smallest x needs.
Channels annulus_reflectance_shared(const std::array<DipoleChannel, 3>& channels, const RdLattice& lattice,
                                    double sigma_mm, double r0, double r1) {
  const double s2 = sigma_mm * sigma_mm;
  const double h = lattice.piece;
  const GaussRule& rule = gauss_rules()[kMaxGaussNodes];
  const BesselFactors& bessel = bessel_factors();
  const double decay = std::exp(-h * h / s2);
  // A piece's 8 nodes as vectors of doubles: the same operations on each node, in the same
  // order, as one node at a time (so the same bits), but the Horner steps of P, each waiting for
  // the last, run for 4 nodes at once.
  using Doubles = xsimd::batch<double>;
  constexpr std::size_t kLanes = Doubles::size;
  static_assert(kMaxGaussNodes % kLanes == 0);
  auto footprint = [&](double r_mm) {
    Channels sum{};
    const std::size_t first = static_cast<std::size_t>(std::max(0.0, std::floor((r_mm - 8.0 * sigma_mm) / h)));
    const std::size_t last = std::min(lattice.rd.size(), static_cast<std::size_t>(std::ceil((r_mm + 8.0 * sigma_mm) / h)));
    if (first >= last) return sum;
    alignas(64) std::array<double, kMaxGaussNodes> gaussian{};
    alignas(64) std::array<double, kMaxGaussNodes> ratio{};
    alignas(64) std::array<double, kMaxGaussNodes> weight{};
    alignas(64) std::array<double, kMaxGaussNodes> factor{};
    for (int k = 0; k < kMaxGaussNodes; ++k) {
      const double d = r_mm - lattice.rho[first][k];
      gaussian[k] = std::exp(-d * d / (2.0 * s2));
      ratio[k] = std::exp((2.0 * d * h - h * h) / (2.0 * s2));
      weight[k] = rule.weights[k] * 0.5 * h;
    }
    const double x_per_rho = r_mm / s2;
    const double inverse_x_per_inverse_rho = s2 / r_mm;
    const double amplitude = sigma_mm / std::sqrt(2.0 * std::numbers::pi * r_mm);
    // Terms of P: until the last is below 1e-17 at the window's smallest x (larger x need fewer).
    const double smallest_x = std::max(kBesselAsymptoticFrom, x_per_rho * lattice.rho[first][0]);
    int terms = 1;
    for (double term = 1.0; terms < 30 && term > 1e-17; ++terms) term *= bessel.asymptotic[terms] / smallest_x;
    for (std::size_t j = first; j < last; ++j) {
      for (std::size_t k = 0; k < kMaxGaussNodes; k += kLanes) {
        const Doubles x = x_per_rho * Doubles::load_unaligned(&lattice.rho[j][k]);
        const Doubles t = inverse_x_per_inverse_rho * Doubles::load_unaligned(&lattice.inverse[j][k]);
        Doubles series(bessel.coefficient[terms - 1]);
        for (int term = terms - 2; term >= 0; --term) series = series * t + bessel.coefficient[term];
        Doubles scaled_i0 = amplitude * Doubles::load_unaligned(&lattice.inverse_sqrt[j][k]) * series;
        if (xsimd::any(x < kBesselAsymptoticFrom)) {
          alignas(64) std::array<double, kLanes> xs;
          alignas(64) std::array<double, kLanes> exact;
          x.store_aligned(xs.data());
          scaled_i0.store_aligned(exact.data());
          for (std::size_t lane = 0; lane < kLanes; ++lane)
            if (xs[lane] < kBesselAsymptoticFrom) exact[lane] = scaled_bessel_i0(xs[lane]);
          scaled_i0 = Doubles::load_aligned(exact.data());
        }
        Doubles g = Doubles::load_aligned(&gaussian[k]), q = Doubles::load_aligned(&ratio[k]);
        (Doubles::load_aligned(&weight[k]) * g * scaled_i0).store_aligned(&factor[k]);
        (g * q).store_aligned(&gaussian[k]);
        (q * decay).store_aligned(&ratio[k]);
      }
      for (int k = 0; k < kMaxGaussNodes; ++k)
        for (int c = 0; c < 3; ++c) sum[c] += factor[k] * lattice.rd[j][k][c];
    }
    return sum;
  };
  auto length = [&](double r) { return resolving_piece(channels[0], sigma_mm, r); };
  return integrate_pieces<Channels>(r0, r1, length, [&](double r) {
    const Channels rd = footprint(r);
    Channels value;
    for (int c = 0; c < 3; ++c) value[c] = 2.0 * std::numbers::pi * r * rd[c];
    return value;
  });
}

}  // namespace

double scaled_bessel_i0(double x) {
  const BesselFactors& factors = bessel_factors();
  if (x < kBesselAsymptoticFrom) {
    // I0(x) = sum_k (x^2/4)^k / (k!)^2: every term positive, so no cancellation; by x = 20 the
    // terms have fallen below 1e-17 of the sum before k = 60.
    const double q = 0.25 * x * x;
    double term = 1.0, sum = 1.0;
    for (int k = 1; k < 60 && term > 1e-17 * sum; ++k) sum += term *= q * factors.power[k];
    return sum * std::exp(-x);
  }
  // e^-x I0(x) ~ (2 pi x)^-1/2 sum_k ((2k-1)!!)^2 / (k! (8x)^k): at x >= 20 the terms fall below
  // 1e-17 within a dozen, long before the series turns to diverge (k ~ 2x).
  const double inverse = 1.0 / x;
  double term = 1.0, sum = 1.0;
  for (int k = 1; k < 30 && term > 1e-17 * sum; ++k) sum += term *= factors.asymptotic[k] * inverse;
  return sum / std::sqrt(2.0 * std::numbers::pi * x);
}

double footprint_rd(const DipoleChannel& channel, double sigma_mm, double r_mm, double near_radius_mm) {
  // The Gaussian kernel is below e^-32 of its peak beyond 8 sigma.
  const double s2 = sigma_mm * sigma_mm;
  auto length = [&](double rho) { return resolving_piece(channel, sigma_mm, rho); };
  return integrate_pieces<double>(std::max(0.0, r_mm - 8.0 * sigma_mm), r_mm + 8.0 * sigma_mm, length, [&](double rho) {
    return far_field_rd(channel, near_radius_mm, rho) * rho / s2 * std::exp(-(r_mm - rho) * (r_mm - rho) / (2.0 * s2)) *
           scaled_bessel_i0(r_mm * rho / s2);
  });
}

double far_field_rd(const DipoleChannel& channel, double near_radius_mm, double r_mm) {
  const double rd = dipole_rd(channel, r_mm);
  if (!(near_radius_mm > 0.0)) return rd;
  return rd * -std::expm1(-r_mm * r_mm / (2.0 * near_radius_mm * near_radius_mm));  // 1 - w, exact near r = 0
}

double near_field_reflectance(const DipoleChannel& channel, double near_radius_mm) {
  if (!(near_radius_mm > 0.0)) return 0.0;
  // w is below e^-50 of its peak beyond 10 R.
  auto length = [&](double r) { return std::min(resolving_piece(channel, 0.0, r), 0.25 * near_radius_mm); };
  return integrate_pieces<double>(0.0, 10.0 * near_radius_mm, length, [&](double r) {
    return 2.0 * std::numbers::pi * r * dipole_rd(channel, r) * std::exp(-r * r / (2.0 * near_radius_mm * near_radius_mm));
  });
}

double dipole_transfer(const DipoleChannel& channel, double k_per_mm) {
  const double q = std::sqrt(channel.sigma_tr * channel.sigma_tr + k_per_mm * k_per_mm);
  return 0.5 * channel.alpha_prime * (std::exp(-channel.z_r * q) + std::exp(-channel.z_v * q));
}

double footprint_sigma_for_spacing(const Material& material, double spacing_mm, double ripple) {
  if (!(spacing_mm > 0.0)) return 0.0;
  const double k = 2.0 * std::numbers::pi / spacing_mm;
  double sigma = 0.0;
  for (const DipoleChannel& channel : dipole_channels(material)) {
    const double points = point_ripple(channel, spacing_mm);
    if (points > ripple) sigma = std::max(sigma, std::sqrt(2.0 * std::log(points / ripple)) / k);
  }
  return sigma;
}

double needed_sample_spacing_mm(const Material& material, double ripple) {
  const std::array<DipoleChannel, 3> channels = dipole_channels(material);
  auto worst_ripple = [&](double spacing) {
    double worst = 0.0;
    for (const DipoleChannel& channel : channels) worst = std::max(worst, point_ripple(channel, spacing));
    return worst;
  };
  // The ripple grows with the spacing: bisect on a log scale.
  double lo = 1e-9, hi = 1e9;
  for (int i = 0; i < 200 && hi / lo > 1.0 + 1e-9; ++i) {
    const double mid = std::sqrt(lo * hi);
    (worst_ripple(mid) <= ripple ? lo : hi) = mid;
  }
  return lo;
}

double dipole_reflectance_within(const DipoleChannel& channel, double radius_mm) {
  return 0.5 * channel.alpha_prime *
         (pole_within(channel.z_r, channel.sigma_tr, radius_mm) + pole_within(channel.z_v, channel.sigma_tr, radius_mm));
}

double dipole_energy_radius(const Material& material, double fraction) {
  double radius = 0.0;
  for (const DipoleChannel& channel : dipole_channels(material)) {
    const double total = dipole_reflectance_within(channel, INFINITY);
    // The cumulative reflectance grows monotonically with R: bisect on a log scale.
    double lo = 1e-9, hi = 1e9;
    for (int i = 0; i < 200 && hi / lo > 1.0 + 1e-9; ++i) {
      const double mid = std::sqrt(lo * hi);
      (dipole_reflectance_within(channel, mid) >= fraction * total ? hi : lo) = mid;
    }
    radius = std::max(radius, hi);
  }
  return radius;
}

std::array<double, 3> RdTable::lookup(double r_mm) const {
  if (!(r_mm >= 0.0) || r_mm >= r_max_mm) return {0.0, 0.0, 0.0};
  const auto upper = std::upper_bound(edges_mm.begin(), edges_mm.end(), r_mm);
  const std::size_t bin = static_cast<std::size_t>(upper - edges_mm.begin()) - 1;
  return entries[std::min(bin, entries.size() - 1)];
}

namespace {

std::vector<double> bin_edges(int size, double r_max_mm, hls::TableMapping mapping, int log_mantissa_bits) {
  std::vector<double> edges(size + 1);
  const int per_octave = 1 << log_mantissa_bits;
  const int octaves = size / per_octave;
  for (int i = 0; i <= size; ++i) {
    double fraction = 0.0;  // of r (Radius) or of r^2 (the others)
    switch (mapping) {
      case hls::TableMapping::Radius: fraction = double(i) / size; break;
      case hls::TableMapping::RadiusSquared: fraction = double(i) / size; break;
      case hls::TableMapping::LogRadiusSquared:
        fraction = i == 0 ? 0.0 : std::ldexp(1.0 + double(i % per_octave) / per_octave, i / per_octave - octaves);
        break;
    }
    edges[i] = mapping == hls::TableMapping::Radius ? fraction * r_max_mm : std::sqrt(fraction) * r_max_mm;
  }
  edges[size] = r_max_mm;
  return edges;
}

}  // namespace

struct RdTableBuild::Entries {
  RdTable table;
  std::array<DipoleChannel, 3> channels;
  bool shared = false;  // channels_share_pieces: the three channels' integrals on one lattice
  RdLattice lattice;
  std::optional<BackgroundLoop> loop;  // last, so that it finishes before the rest goes

  void fill(std::size_t i) {
    const double sigma = table.footprint_sigma_mm, near = table.near_field_radius_mm;
    const double r0 = table.edges_mm[i], r1 = table.edges_mm[i + 1];
    const double annulus_area = std::numbers::pi * (r1 * r1 - r0 * r0);
    if (shared) {
      const Channels reflectance = annulus_reflectance_shared(channels, lattice, sigma, r0, r1);
      for (int c = 0; c < 3; ++c) table.entries[i][c] = reflectance[c] / annulus_area;
      return;
    }
    for (int c = 0; c < 3; ++c)
      table.entries[i][c] = table.interpolate ? (sigma > 0.0 ? footprint_rd(channels[c], sigma, r0, near) : far_field_rd(channels[c], near, r0))
                                              : annulus_reflectance(channels[c], sigma, near, r0, r1) / annulus_area;
  }
};

RdTableBuild::RdTableBuild(const Material& material, int size, double r_max_mm, hls::TableMapping mapping, bool interpolate,
                           int log_mantissa_bits, double footprint_sigma_mm, double near_field_radius_mm)
    : entries_(std::make_unique<Entries>()) {
  if (size < 1) throw InputError("Rd table size must be at least 1, got " + std::to_string(size));
  if (!(r_max_mm > 0.0) || !std::isfinite(r_max_mm))
    throw InputError("Rd table range must be finite and > 0 mm, got " + std::to_string(r_max_mm));
  if (mapping == hls::TableMapping::LogRadiusSquared) {
    if (log_mantissa_bits < 0 || log_mantissa_bits > 16 || size % (1 << log_mantissa_bits) != 0)
      throw InputError("Rd table size " + std::to_string(size) + " is not a whole number of octaves of " +
                               std::to_string(1 << log_mantissa_bits) + " bins (log mapping)");
    if (interpolate) throw InputError("Rd table interpolation is not available with the log mapping");
  }
  if (!(footprint_sigma_mm >= 0.0) || !std::isfinite(footprint_sigma_mm))
    throw InputError("Rd table footprint sigma must be finite and >= 0 mm, got " + std::to_string(footprint_sigma_mm));
  if (!(near_field_radius_mm >= 0.0) || !std::isfinite(near_field_radius_mm))
    throw InputError("Rd table near-field radius must be finite and >= 0 mm, got " + std::to_string(near_field_radius_mm));
  Entries& e = *entries_;
  RdTable& table = e.table;
  table.r_max_mm = r_max_mm;
  table.mapping = mapping;
  table.interpolate = interpolate;
  table.log_mantissa_bits = log_mantissa_bits;
  table.footprint_sigma_mm = footprint_sigma_mm;
  table.near_field_radius_mm = near_field_radius_mm;
  table.edges_mm = bin_edges(size, r_max_mm, mapping, log_mantissa_bits);
  table.entries.resize(size);
  e.channels = dipole_channels(material);
  e.shared = !interpolate && channels_share_pieces(e.channels, footprint_sigma_mm);
  if (e.shared) e.lattice = empty_rd_lattice(footprint_sigma_mm, r_max_mm);
  // The lattice's pieces, then the entries, which read them. Chunks of about 10 us on the bunny's
  // table (16 pieces, 4 entries): a worker that has one in hand when the caller's next parallel_for
  // starts joins it that much later.
  std::vector<BackgroundLoop::Stage> stages;
  stages.push_back({e.lattice.rd.size(), 16, [&e](std::size_t begin, std::size_t end) {
                      for (std::size_t j = begin; j < end; ++j)
                        fill_rd_lattice_piece(e.lattice, e.channels, e.table.footprint_sigma_mm, e.table.near_field_radius_mm, j);
                    }});
  stages.push_back({static_cast<std::size_t>(size), 4, [&e](std::size_t begin, std::size_t end) {
                      for (std::size_t i = begin; i < end; ++i) e.fill(i);
                    }});
  e.loop.emplace(std::move(stages));
}

RdTableBuild::~RdTableBuild() = default;

RdTable RdTableBuild::take() {
  entries_->loop->finish();
  return std::move(entries_->table);
}

RdTable build_rd_table(const Material& material, int size, double r_max_mm, hls::TableMapping mapping, bool interpolate,
                       int log_mantissa_bits, double footprint_sigma_mm, double near_field_radius_mm) {
  return RdTableBuild(material, size, r_max_mm, mapping, interpolate, log_mantissa_bits, footprint_sigma_mm,
                      near_field_radius_mm)
      .take();
}

}  // namespace sss
