// Schlick's Fresnel transmittance: limits, and the kernel against the reference's own version.
#include "hls/kernels/fresnel.h"
#include "host/reference.h"

#include <catch2/catch.hpp>

TEST_CASE("fresnel: Schlick limits", "[fresnel]") {
  // Glass (eta 1.5) reflects 4 % at normal incidence: ((1.5 - 1) / (1.5 + 1))^2 = 0.04.
  CHECK(hls::schlick_f0(1.5) == Approx(0.04));
  CHECK(hls::schlick_f0(1.0) == 0.0);
  const float f0 = static_cast<float>(hls::schlick_f0(1.3));
  CHECK(hls::schlick_transmittance(1.0f, f0) == Approx(1.0f - f0));       // normal incidence
  CHECK(hls::schlick_transmittance(0.0f, f0) == Approx(0.0f).margin(1e-7));  // grazing: total reflection
  CHECK(hls::schlick_transmittance(-0.5f, f0) == Approx(0.0f).margin(1e-7)); // from behind: nothing enters
  CHECK(hls::schlick_transmittance(1.5f, f0) == Approx(1.0f - f0));         // cos clamped to 1
  float previous = -1.0f;
  for (int i = 0; i <= 100; ++i) {
    const float t = hls::schlick_transmittance(i / 100.0f, f0);
    CHECK(t >= previous);  // more transmission towards normal incidence
    CHECK(t >= 0.0f);
    CHECK(t <= 1.0f);
    previous = t;
  }
}

TEST_CASE("fresnel: the kernel's Schlick matches the reference's independent implementation", "[fresnel]") {
  for (double eta : {1.0, 1.3, 1.5, 2.5}) {
    const float f0 = static_cast<float>(hls::schlick_f0(eta));
    for (int i = -10; i <= 110; ++i) {
      const double c = i / 100.0;
      INFO("eta " << eta << " cos " << c);
      CHECK(hls::schlick_transmittance(static_cast<float>(c), f0) ==
            Approx(sss::reference_fresnel_transmittance(eta, c)).margin(1e-6));
    }
  }
}
