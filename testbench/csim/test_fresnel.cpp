// Schlick's Fresnel transmittance: limits, and the kernel against the reference's own version.
#include "hls/kernels/fresnel.h"
#include "host/physics/reference.h"

#include <catch2/catch.hpp>

namespace {

// The kernel's Schlick in float (formats are ignored by float arithmetic).
float ft(float cos_theta, float f0) { return hls::schlick_transmittance(cos_theta, 1.0f - f0, hls::Format{}); }

}  // namespace

TEST_CASE("fresnel: Schlick limits", "[fresnel]") {
  // Glass (eta 1.5) reflects 4 % at normal incidence: ((1.5 - 1) / (1.5 + 1))^2 = 0.04.
  CHECK(hls::schlick_f0(1.5) == Approx(0.04));
  CHECK(hls::schlick_f0(1.0) == 0.0);
  const float f0 = static_cast<float>(hls::schlick_f0(1.3));
  CHECK(ft(1.0f, f0) == Approx(1.0f - f0));       // normal incidence
  CHECK(ft(0.0f, f0) == Approx(0.0f).margin(1e-7));  // grazing: total reflection
  CHECK(ft(-0.5f, f0) == Approx(0.0f).margin(1e-7)); // from behind: nothing enters
  CHECK(ft(1.5f, f0) == Approx(1.0f - f0));         // cos clamped to 1
  float previous = -1.0f;
  for (int i = 0; i <= 100; ++i) {
    const float t = ft(i / 100.0f, f0);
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
      CHECK(ft(static_cast<float>(c), f0) ==
            Approx(sss::reference_fresnel_transmittance(eta, c)).margin(1e-6));
    }
  }
}
