// The dipole diffusion approximation of Jensen, Marschner, Levoy and Hanrahan 2001
// ("A Practical Model for Subsurface Light Transport", section 4 and eq. (4)), in double, and
// the Rd table the hardware reads (paper 3.2).
#pragma once

#include "hls/kernels/formats.h"
#include "host/scene/material.h"

#include <array>
#include <cmath>
#include <memory>
#include <numbers>
#include <vector>

namespace sss {

// Derived constants of one colour channel; every length in mm.
struct DipoleChannel {
  double sigma_t_prime;  // reduced extinction sigma_t' = sigma_s' + sigma_a
  double alpha_prime;    // reduced albedo alpha' = sigma_s' / sigma_t'
  double sigma_tr;       // effective transport coefficient sqrt(3 sigma_a sigma_t')
  double fdr;            // diffuse Fresnel reflectance Fdr(eta)
  double a;              // boundary term A = (1 + Fdr) / (1 - Fdr)
  double z_r;            // depth of the real source, 1 / sigma_t'
  double z_v;            // height of the virtual source, z_r (1 + 4A/3)
};

// Fdr(eta): the polynomial fits quoted by Jensen 2001 (eta >= 1; Egan-Hilgeman for eta < 1).
double diffuse_fresnel_reflectance(double eta);

DipoleChannel dipole_channel(double sigma_s_prime, double sigma_a, double eta);
std::array<DipoleChannel, 3> dipole_channels(const Material& material);

// Rd(r) in mm^-2 (Jensen 2001 eq. (4)):
//   alpha'/(4 pi) [ z_r (sigma_tr d_r + 1) e^(-sigma_tr d_r) / d_r^3
//                 + z_v (sigma_tr d_v + 1) e^(-sigma_tr d_v) / d_v^3 ],
// d_r = sqrt(r^2 + z_r^2), d_v = sqrt(r^2 + z_v^2). In double for the host; in float only to
// measure what the table saves (the float-analytic mode, the paper's "without Rd table" row).
template <class Real>
Real dipole_rd(const DipoleChannel& channel, Real r_mm) {
  const Real sigma_tr = static_cast<Real>(channel.sigma_tr);
  auto pole = [&](Real z) {
    const Real d = std::sqrt(r_mm * r_mm + z * z);
    return z * (sigma_tr * d + Real(1)) * std::exp(-sigma_tr * d) / (d * d * d);
  };
  return static_cast<Real>(channel.alpha_prime / (4.0 * std::numbers::pi)) *
         (pole(static_cast<Real>(channel.z_r)) + pole(static_cast<Real>(channel.z_v)));
}

// Integral of 2 pi r Rd(r) over [0, R]: since d/dd(-e^(-s d)/d) = (s d + 1) e^(-s d)/d^2, each
// pole integrates in closed form to  alpha'/2 (e^(-sigma_tr z) - z e^(-sigma_tr D)/D),
// D = sqrt(R^2 + z^2). Used to choose the table range by the energy it keeps.
double dipole_reflectance_within(const DipoleChannel& channel, double radius_mm);

// Smallest radius (mm) that keeps `fraction` of the total diffuse reflectance in every channel.
double dipole_energy_radius(const Material& material, double fraction);

// Rd seen through the footprint of a sample that stands for an area: Rd convolved with a
// normalised 2-D Gaussian of standard deviation sigma,
//   Rd_sigma(r) = integral over rho of Rd(rho) (rho / sigma^2) e^(-(r - rho)^2 / (2 sigma^2)) I0e(r rho / sigma^2),
// I0e(x) = I0(x) e^-x (the Gaussian's angular integral in polar coordinates about x_in). It keeps
// Rd's energy (the Gaussian has unit mass) and, with sigma = half the sample spacing, the
// footprints of a square grid nearly sum to one, so a uniformly lit plane sampled at a spacing
// coarser than the mean free path comes out flat instead of a dot per sample.
// With `near_radius_mm` > 0, of the far field only (far_field_rd).
double footprint_rd(const DipoleChannel& channel, double sigma_mm, double r_mm, double near_radius_mm = 0.0);

// Rd split in two at a radius R: Rd = Rd w + Rd (1 - w), w(r) = e^(-r^2 / (2 R^2)). The near field
// Rd w is the part that detail of the irradiance finer than the samples' spacing shows through;
// the render takes it from the pixels' own irradiance around x_out, weighted by Rd w and scaled
// to its integral (near_field_reflectance; host/physics/near_field.h), and the samples carry the
// far field Rd (1 - w), which is zero at r = 0 and smooth over R, through the table. With R a
// few footprint sigmas, the detail the footprint blurs away is what the pixels give back.
double far_field_rd(const DipoleChannel& channel, double near_radius_mm, double r_mm);

// Integral of 2 pi r Rd(r) w(r) over the plane: the near field's share of the total diffuse
// reflectance (0 for R = 0).
double near_field_reflectance(const DipoleChannel& channel, double near_radius_mm);

// e^-x I0(x) for x >= 0 (I0: the modified Bessel function of the first kind, order 0), the
// angular mean of the footprint's Gaussian over a circle; to about 1e-15, and finite where I0
// alone overflows.
double scaled_bessel_i0(double x);

// The 2-D Fourier transform of Rd over the plane at angular frequency k (mm^-1), in closed form:
// each pole z (s d + 1) e^(-s d) / d^3 = -d/dz (e^(-s d) / d), and e^(-s d) / d transforms to
// 2 pi e^(-z q) / q with q = sqrt(s^2 + k^2), so Rd^(k) = alpha'/2 (e^(-z_r q) + e^(-z_v q)); at k = 0
// the total diffuse reflectance.
double dipole_transfer(const DipoleChannel& channel, double k_per_mm);

// The smallest footprint sigma (mm) for samples `spacing_mm` apart: point samples on a grid of
// spacing s show a ripple ("a dot per sample") of about 4 Rd^(2 pi / s) / Rd^(0) (the first ring
// of the grid's reciprocal lattice), and a Gaussian footprint multiplies it by
// e^(-sigma^2 (2 pi / s)^2 / 2); sigma is the least that brings it below `ripple` in every channel
// (0 when point samples already do), since every bit of it also blurs the image.
double footprint_sigma_for_spacing(const Material& material, double spacing_mm, double ripple);

// The largest spacing (mm) at which point samples leave a ripple below `ripple` in every channel:
// the spacing the material needs for the paper's algorithm without a footprint (about the
// shortest z_r = mean free path 1 / sigma_t' for a 1 % ripple).
double needed_sample_spacing_mm(const Material& material, double ripple);

// The Rd table: `size` bins in r, by the address mapping of the Rd ROM (hls/kernels/rd_rom.h):
// equal steps of r (Radius), of r^2 (RadiusSquared), or 2^m bins per octave of r^2 / r_max^2
// (LogRadiusSquared, size = octaves * 2^m, the first bin reaching down to r = 0). Each word is,
// per channel, the mean of Rd over its annulus weighted by area (2 pi r dr), computed by
// Gauss-Legendre quadrature of dipole_rd (or of footprint_rd when footprint_sigma_mm > 0), so the
// table conserves the reflected energy inside r_max whatever its size; with interpolation it is
// instead Rd at the bin's lower edge. r >= r_max reads as zero. With near_field_radius_mm > 0 the
// table holds the far field only (far_field_rd).
struct RdTable {
  double r_max_mm = 0.0;
  hls::TableMapping mapping = hls::TableMapping::Radius;
  bool interpolate = false;
  int log_mantissa_bits = 6;
  double footprint_sigma_mm = 0.0;  // 0: point samples (the paper's Rd)
  double near_field_radius_mm = 0.0;  // 0: the whole of Rd (the paper's); else its far field
  std::vector<double> edges_mm;  // size + 1 bin edges, from 0 to r_max
  std::vector<std::array<double, 3>> entries;

  // The word of r's bin (zero beyond the table); without interpolation, what the hardware reads.
  std::array<double, 3> lookup(double r_mm) const;
};

RdTable build_rd_table(const Material& material, int size, double r_max_mm,
                       hls::TableMapping mapping = hls::TableMapping::Radius, bool interpolate = false,
                       int log_mantissa_bits = 6, double footprint_sigma_mm = 0.0, double near_field_radius_mm = 0.0);

// build_rd_table in two steps, for a caller with other work to do meanwhile: the constructor checks
// the inputs and prepares the bins, then leaves the entries to the worker threads' idle time (a
// BackgroundLoop, host/support/parallel.h); take() finishes them and returns the table, the same
// as build_rd_table's.
class RdTableBuild {
 public:
  RdTableBuild(const Material& material, int size, double r_max_mm, hls::TableMapping mapping, bool interpolate,
               int log_mantissa_bits, double footprint_sigma_mm, double near_field_radius_mm);
  ~RdTableBuild();
  RdTableBuild(const RdTableBuild&) = delete;
  RdTableBuild& operator=(const RdTableBuild&) = delete;
  RdTable take();

 private:
  struct Entries;
  std::unique_ptr<Entries> entries_;
};

}  // namespace sss
