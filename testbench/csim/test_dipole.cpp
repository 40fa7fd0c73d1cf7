// The dipole and its table against Jensen et al. 2001's closed forms.
#include "host/physics/dipole.h"
#include "jensen_closed_forms.h"

#include <catch2/catch.hpp>

#include <cmath>
#include <numbers>

using namespace sss;
using sss::test::jensen_total_reflectance;

namespace {

const char* kPresets[] = {"apple", "chicken1", "chicken2", "cream", "ketchup", "marble",
                          "potato", "skimmilk", "skin1", "skin2", "spectralon", "wholemilk"};

double table_reflectance(const RdTable& table, int channel) {
  double sum = 0.0;
  for (std::size_t i = 0; i < table.entries.size(); ++i) {
    const double r0 = table.edges_mm[i], r1 = table.edges_mm[i + 1];
    sum += table.entries[i][channel] * std::numbers::pi * (r1 * r1 - r0 * r0);  // word times annulus area
  }
  return sum;
}

}  // namespace

TEST_CASE("dipole: integral of 2 pi r Rd over the table matches Jensen's total diffuse reflectance within 1%",
          "[dipole]") {
  for (const char* name : kPresets) {
    const Material m = material_preset(name);
    const RdTable table = build_rd_table(m, 1024, dipole_energy_radius(m, 0.999));
    for (int c = 0; c < 3; ++c) {
      INFO(name << " channel " << c);
      const double expected = jensen_total_reflectance(m.sigma_s_prime[c], m.sigma_a[c], m.eta);
      CHECK(table_reflectance(table, c) == Approx(expected).epsilon(0.01));
    }
  }
}

TEST_CASE("dipole: every address mapping's table keeps the energy (r, r^2, log r^2)", "[dipole]") {
  for (const char* name : {"skin1", "marble", "ketchup"}) {
    const Material m = material_preset(name);
    const double r_max = dipole_energy_radius(m, 0.999);
    for (hls::TableMapping mapping : {hls::TableMapping::RadiusSquared, hls::TableMapping::LogRadiusSquared}) {
      const RdTable table = build_rd_table(m, 1024, r_max, mapping, false, 6);
      REQUIRE(table.edges_mm.size() == 1025);
      for (int c = 0; c < 3; ++c) {
        INFO(name << " mapping " << int(mapping) << " channel " << c);
        CHECK(table_reflectance(table, c) ==
              Approx(jensen_total_reflectance(m.sigma_s_prime[c], m.sigma_a[c], m.eta)).epsilon(0.01));
      }
    }
  }
}

TEST_CASE("dipole: the closed-form cumulative reflectance tends to Jensen's total", "[dipole]") {
  for (const char* name : kPresets) {
    const Material m = material_preset(name);
    for (int c = 0; c < 3; ++c) {
      const DipoleChannel channel = dipole_channel(m.sigma_s_prime[c], m.sigma_a[c], m.eta);
      INFO(name << " channel " << c);
      CHECK(dipole_reflectance_within(channel, INFINITY) ==
            Approx(jensen_total_reflectance(m.sigma_s_prime[c], m.sigma_a[c], m.eta)).epsilon(1e-9));
      CHECK(dipole_reflectance_within(channel, 0.0) == Approx(0.0).margin(1e-12));
    }
  }
}

TEST_CASE("dipole: Fdr at eta = 1 is close to zero and A to one (no index mismatch)", "[dipole]") {
  CHECK(diffuse_fresnel_reflectance(1.0) == Approx(0.0).margin(0.005));
  const DipoleChannel c = dipole_channel(1.0, 0.01, 1.0);
  CHECK(c.a == Approx(1.0).margin(0.01));
}

TEST_CASE("dipole: piecewise-constant table converges at first order in the spacing", "[dipole]") {
  // The area-weighted L2 distance between a smooth function and its cell means is O(h): halving
  // the spacing halves it. Checked on marble over a fixed range, away from the table's end.
  const Material m = material_preset("marble");
  const DipoleChannel red = dipole_channels(m)[0];
  auto l2_error = [&](int size) {
    const RdTable table = build_rd_table(m, size, 20.0);
    double sum = 0.0;
    const int samples = 40000;
    for (int k = 0; k < samples; ++k) {
      const double r = (k + 0.5) * 20.0 / samples;
      const double d = table.lookup(r)[0] - dipole_rd(red, r);
      sum += d * d * r;
    }
    return std::sqrt(sum);
  };
  const double e128 = l2_error(128), e256 = l2_error(256), e512 = l2_error(512);
  CHECK(e128 / e256 == Approx(2.0).epsilon(0.25));
  CHECK(e256 / e512 == Approx(2.0).epsilon(0.25));
}

TEST_CASE("dipole: distances at or beyond the table's range read as zero", "[dipole]") {
  const RdTable table = build_rd_table(material_preset("skin1"), 64, 10.0);
  CHECK(table.lookup(10.0)[0] == 0.0);
  CHECK(table.lookup(1e9)[2] == 0.0);
  CHECK(table.lookup(-1.0)[1] == 0.0);
  CHECK(table.lookup(0.0)[0] > 0.0);
}

TEST_CASE("dipole: bad table parameters are refused with a message", "[dipole]") {
  const Material m = material_preset("skin1");
  REQUIRE_THROWS_WITH(build_rd_table(m, 0, 10.0), Catch::Contains("size"));
  REQUIRE_THROWS_WITH(build_rd_table(m, 16, 0.0), Catch::Contains("range"));
  REQUIRE_THROWS_WITH(material_preset("unobtainium"), Catch::Contains("unobtainium"));
}
