// The sample footprint (host/physics/dipole.h footprint_rd, dipole_transfer, footprint_sigma_for_spacing)
// against closed forms and the physics it claims: energy kept, the dipole's Fourier transform
// against a numerical Hankel transform, and a uniformly lit plane sampled on a square grid coming
// out flat with the footprint and dotted without it.
#include "host/physics/dipole.h"
#include "jensen_closed_forms.h"
#include "simpson.h"

#include <catch2/catch.hpp>

#include <cmath>
#include <numbers>

using namespace sss;
using sss::test::simpson;

TEST_CASE("footprint: Rd convolved with the Gaussian keeps the total diffuse reflectance", "[footprint]") {
  for (const char* name : {"marble", "skin1", "skimmilk"}) {
    const Material m = material_preset(name);
    for (int c = 0; c < 3; ++c) {
      const DipoleChannel channel = dipole_channel(m.sigma_s_prime[c], m.sigma_a[c], m.eta);
      const double total = sss::test::jensen_total_reflectance(m.sigma_s_prime[c], m.sigma_a[c], m.eta);
      for (double sigma : {0.1 * channel.z_r, channel.z_r, 5.0 * channel.z_r}) {
        // Out to where what is left of Rd is below 1e-6 of the total (plus the footprint's reach).
        double radius = 1.0;
        while (total - sss::test::jensen_reflectance_within(m.sigma_s_prime[c], m.sigma_a[c], m.eta, radius) > 1e-6 * total)
          radius *= 1.5;
        radius += 8.0 * sigma;
        // In u = sqrt(r): the peak near r = 0 gets the nodes it needs.
        const double integral = simpson(
            [&](double u) { return 2.0 * u * 2.0 * std::numbers::pi * u * u * footprint_rd(channel, sigma, u * u); }, 0.0,
            std::sqrt(radius), 4000);
        INFO(name << " channel " << c << " sigma " << sigma);
        CHECK(integral == Approx(total).epsilon(2e-4));
      }
    }
  }
}

TEST_CASE("footprint: a vanishing footprint is Rd itself", "[footprint]") {
  const Material m = material_preset("skin1");
  const DipoleChannel channel = dipole_channel(m.sigma_s_prime[1], m.sigma_a[1], m.eta);
  for (double r : {0.0, channel.z_r, 5.0 * channel.z_r})
    CHECK(footprint_rd(channel, 1e-3 * channel.z_r, r) == Approx(dipole_rd(channel, r)).epsilon(1e-3));
}

TEST_CASE("footprint: the dipole's transfer function equals a numerical Hankel transform of Rd", "[footprint]") {
  // Rd^(k) = 2 pi integral of r J0(k r) Rd(r) dr, evaluated here with the Bessel function.
  const Material m = material_preset("marble");
  const DipoleChannel channel = dipole_channel(m.sigma_s_prime[2], m.sigma_a[2], m.eta);
  for (double k : {0.0, 0.5 / channel.z_r, 2.0 / channel.z_r}) {
    const double hankel = simpson(
        [&](double u) {
          const double r = u * u;
          return 2.0 * u * 2.0 * std::numbers::pi * r * std::cyl_bessel_j(0.0, k * r) * dipole_rd(channel, r);
        },
        0.0, std::sqrt(4000.0 * channel.z_r), 200000);
    INFO("k = " << k);
    CHECK(dipole_transfer(channel, k) == Approx(hankel).epsilon(1e-4));
  }
}

TEST_CASE("footprint: a uniformly lit plane sampled on a square grid 4x coarser than the mean free path comes out "
          "flat with the footprint (and with the near field from the pixel), dotted without",
          "[footprint]") {
  const Material m = material_preset("marble");
  const double spacing = 4.0 / (m.sigma_s_prime[0] + m.sigma_a[0]);
  const double sigma = footprint_sigma_for_spacing(m, spacing, 0.01);
  REQUIRE(sigma > 0.0);
  enum class Kind { Point, Footprint, NearField };
  for (int c = 0; c < 3; ++c) {
    const DipoleChannel channel = dipole_channel(m.sigma_s_prime[c], m.sigma_a[c], m.eta);
    const double total = sss::test::jensen_total_reflectance(m.sigma_s_prime[c], m.sigma_a[c], m.eta);
    // B(x) = sum over the grid of E * area * Rd(|x - x_ij|), E = 1, area = spacing^2, out to 60 mm;
    // with the near field, E R_near plus the grid's sum of the far field through the footprint.
    const int reach = static_cast<int>(60.0 / spacing);
    auto b = [&](double x, double y, Kind kind) {
      double sum = kind == Kind::NearField ? near_field_reflectance(channel, sigma) : 0.0;
      for (int i = -reach; i <= reach; ++i)
        for (int j = -reach; j <= reach; ++j) {
          const double r = std::hypot(x - i * spacing, y - j * spacing);
          sum += spacing * spacing *
                 (kind == Kind::Point ? dipole_rd(channel, r) : footprint_rd(channel, sigma, r, kind == Kind::NearField ? sigma : 0.0));
        }
      return sum;
    };
    for (Kind kind : {Kind::Point, Kind::Footprint, Kind::NearField}) {
      double lo = INFINITY, hi = 0.0;
      for (double fx : {0.0, 0.25, 0.5})
        for (double fy : {0.0, 0.25, 0.5}) {  // on a sample, between two, at a cell's centre
          const double value = b(fx * spacing, fy * spacing, kind) / total;
          lo = std::min(lo, value), hi = std::max(hi, value);
        }
      INFO("channel " << c << " kind " << static_cast<int>(kind) << ": " << lo << ".." << hi);
      if (kind == Kind::Point) {
        CHECK(hi - lo > 0.2);  // a dot per sample
      } else {
        // The sigma was chosen for a 1 % ripple from the first ring of the grid's reciprocal
        // lattice; the next rings add a little.
        CHECK(lo > 0.985);
        CHECK(hi < 1.015);
      }
    }
  }
}

TEST_CASE("footprint: e^-x I0(x) agrees with libstdc++'s Bessel function", "[footprint]") {
  // A second implementation (std::cyl_bessel_i), wherever I0 itself is finite.
  for (double x = 0.0; x < 700.0; x = x < 40.0 ? x + 0.0625 : x * 1.01) {
    INFO("x = " << x);
    const double expected = std::cyl_bessel_i(0.0, x) * std::exp(-x);
    CHECK(std::abs(sss::scaled_bessel_i0(x) - expected) <= 1e-13 * expected);
  }
}

TEST_CASE("footprint: the Rd table's words are Rd_sigma's mean over each bin, whichever way the table shares its nodes",
          "[footprint]") {
  // The table integrates the three channels on one lattice of nodes when the footprint is narrow
  // against every z_r, and each channel on its own otherwise; either way a word must be the
  // area-weighted mean of footprint_rd over its annulus (here by Simpson in r).
  for (const char* name : {"skimmilk", "marble"}) {
    const Material m = material_preset(name);
    const std::array<DipoleChannel, 3> channels = dipole_channels(m);
    const double z_r = std::min({channels[0].z_r, channels[1].z_r, channels[2].z_r});
    for (double sigma : {0.3 * z_r, 3.0 * z_r}) {
      for (hls::TableMapping mapping : {hls::TableMapping::Radius, hls::TableMapping::LogRadiusSquared}) {
        const RdTable table = build_rd_table(m, 256, 20.0 * z_r, mapping, false, 4, sigma);
        for (std::size_t i : {std::size_t{0}, std::size_t{3}, std::size_t{40}, std::size_t{200}, std::size_t{255}}) {
          const double r0 = table.edges_mm[i], r1 = table.edges_mm[i + 1];
          for (int c = 0; c < 3; ++c) {
            const double mean = simpson([&](double r) { return 2.0 * std::numbers::pi * r * footprint_rd(channels[c], sigma, r); },
                                        r0, r1, 64) / (std::numbers::pi * (r1 * r1 - r0 * r0));
            INFO(name << " sigma " << sigma << " bin " << i << " channel " << c);
            CHECK(table.entries[i][c] == Approx(mean).epsilon(1e-9));
          }
        }
      }
    }
  }
}
