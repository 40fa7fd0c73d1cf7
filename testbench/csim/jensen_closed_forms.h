// Jensen et al. 2001's closed forms for the dipole, written here from the paper for the tests,
// independently of host/physics/dipole.cpp: the yardstick of the yardstick.
#pragma once

#include <cmath>

namespace sss::test {

inline double jensen_fresnel_diffuse(double eta) { return -1.440 / (eta * eta) + 0.710 / eta + 0.668 + 0.0636 * eta; }
inline double jensen_boundary_a(double eta) { return (1.0 + jensen_fresnel_diffuse(eta)) / (1.0 - jensen_fresnel_diffuse(eta)); }

// Total diffuse reflectance of a semi-infinite medium (section 4, the integral of Rd over the
// plane): alpha'/2 (1 + exp(-4/3 A sqrt(3 (1 - alpha')))) exp(-sqrt(3 (1 - alpha'))).
inline double jensen_total_reflectance(double sigma_s_prime, double sigma_a, double eta) {
  const double alpha = sigma_s_prime / (sigma_s_prime + sigma_a);
  const double s = std::sqrt(3.0 * (1.0 - alpha));
  return 0.5 * alpha * (1.0 + std::exp(-4.0 / 3.0 * jensen_boundary_a(eta) * s)) * std::exp(-s);
}

// The dipole's parameters (section 4): reduced albedo alpha', effective transport coefficient
// sigma_tr = sqrt(3 sigma_a sigma_t'), and the depths of the real and virtual sources.
struct JensenDipole {
  double alpha, sigma_tr, z_r, z_v;
  JensenDipole(double sigma_s_prime, double sigma_a, double eta) {
    const double sigma_t = sigma_s_prime + sigma_a;
    alpha = sigma_s_prime / sigma_t;
    sigma_tr = std::sqrt(3.0 * sigma_a * sigma_t);
    z_r = 1.0 / sigma_t;
    z_v = z_r * (1.0 + 4.0 / 3.0 * jensen_boundary_a(eta));
  }
};

// The part of it from within a disk of radius R around x_out: each pole z (s d + 1) e^(-s d) / d^3
// has the 2 pi r dr antiderivative -z e^(-s d) / d in d = sqrt(r^2 + z^2).
inline double jensen_reflectance_within(double sigma_s_prime, double sigma_a, double eta, double radius) {
  const JensenDipole dipole(sigma_s_prime, sigma_a, eta);
  auto pole = [&](double z) {
    const double d = std::hypot(radius, z);
    return std::exp(-dipole.sigma_tr * z) - z * std::exp(-dipole.sigma_tr * d) / d;
  };
  return 0.5 * dipole.alpha * (pole(dipole.z_r) + pole(dipole.z_v));
}

// The dipole's diffuse reflectance at distance r (eq. 4 of Jensen et al. 2001):
// alpha'/(4 pi) [z_r (s d_r + 1) e^(-s d_r) / d_r^3 + z_v (s d_v + 1) e^(-s d_v) / d_v^3].
inline double jensen_rd(double sigma_s_prime, double sigma_a, double eta, double r) {
  const JensenDipole dipole(sigma_s_prime, sigma_a, eta);
  auto pole = [&](double z) {
    const double d = std::hypot(r, z);
    return z * (dipole.sigma_tr * d + 1.0) * std::exp(-dipole.sigma_tr * d) / (d * d * d);
  };
  return dipole.alpha / (4.0 * 3.14159265358979323846) * (pole(dipole.z_r) + pole(dipole.z_v));
}

}  // namespace sss::test
