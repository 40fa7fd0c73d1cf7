// Sampler kernel (pass 1 of the paper, eq. (3)): for each STL entry, the irradiance
//   E(x_in) = sum over lights l of  V_l * L_l * falloff_l * Ft(eta, w_l) * max(N_in . w_l, 0)
// with V_l the host's visibility bit. Directional lights have falloff 1; point lights 1/d^2,
// and their direction w = (p_l - x_in) / d needs 1/sqrt(d^2), computed once as rsqrt.
#pragma once

#include "hls/kernels/fresnel.h"
#include "hls/kernels/records.h"
#include "hls/stream.h"

#include <cstddef>
#include <vector>

namespace hls {

template <class Num>
struct SamplerLight {
  bool is_point = false;
  Vec3<Num> direction_or_position;  // unit vector towards the light, or the light's position
  Rgb<Num> intensity;               // irradiance at normal incidence, or intensity / mm^2 per unit^2
};

template <class Num>
struct SamplerConfig {
  std::vector<SamplerLight<Num>> lights;
  Num fresnel_f0;
};

template <class Num>
Rgb<Num> irradiance_at(const StlEntry<Num>& entry, const VisibilityWord* visibility,
                       const SamplerConfig<Num>& config) {
  const Num zero(0.0f);
  Rgb<Num> irradiance{zero, zero, zero};
  for (std::size_t l = 0; l < config.lights.size(); ++l) {
    const SamplerLight<Num>& light = config.lights[l];
    const bool visible = (visibility[l / kLightsPerVisibilityWord] >> (l % kLightsPerVisibilityWord)) & 1u;
    Vec3<Num> towards = light.direction_or_position;
    Num falloff(1.0f);
    if (light.is_point) {
      const Vec3<Num> d = light.direction_or_position - entry.position;
      const Num inv_distance = rsqrt(dot(d, d));
      towards = {d.x * inv_distance, d.y * inv_distance, d.z * inv_distance};
      falloff = inv_distance * inv_distance;
    }
    const Num cos_theta = dot(entry.normal, towards);
    const Num weight = schlick_transmittance(cos_theta, config.fresnel_f0) * max(cos_theta, zero) * falloff;
    irradiance = irradiance + scale(light.intensity, select(visible, weight, zero));
  }
  return irradiance;
}

// Streams `count` STL entries (and their visibility words) to irradiance samples.
template <class Num>
void sampler(Stream<StlEntry<Num>>& stl, Stream<VisibilityWord>& visibility,
             Stream<IrradianceSample<Num>>& out, std::size_t count, const SamplerConfig<Num>& config) {
  const int words = visibility_words(static_cast<int>(config.lights.size()));
  std::vector<VisibilityWord> entry_visibility(words > 0 ? words : 1, 0u);
  for (std::size_t i = 0; i < count; ++i) {
    const StlEntry<Num> entry = stl.read();
    for (int w = 0; w < words; ++w) entry_visibility[w] = visibility.read();
    out.write({entry.position, irradiance_at(entry, entry_visibility.data(), config), entry.area_mm2});
  }
}

}  // namespace hls
