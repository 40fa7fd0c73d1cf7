// Sampler kernel (pass 1 of the paper, eq. (3)): for each STL entry, the irradiance
//   E(x_in) = sum over lights l of  V_l * L_l * falloff_l * Ft(eta, w_l) * max(N_in . w_l, 0)
// with V_l the fraction of the entry's area that sees light l, from the host's occlusion rays
// (the paper's V is one bit, the sample point's own ray: where a shadow's edge crosses the area
// the whole area then takes the one point's light or darkness). Directional lights have
// falloff 1; point lights 1/d^2, and their direction w = (p_l - x_in) / d needs
// 1/d = rsqrt(d^2) (hls/math.h: ROM seed and Newton steps), from which both w and 1/d^2 follow
// without a divider.
// Everything is in the host's normalised units (hls/kernels/formats.h).
#pragma once

#include "hls/kernels/formats.h"
#include "hls/kernels/fresnel.h"
#include "hls/kernels/records.h"
#include "hls/math.h"
#include "hls/stream.h"

#include <cstddef>
#include <vector>

namespace hls {

template <class Num>
struct SamplerLight {
  bool is_point = false;            // a property of the design, not of the data: no branch in hardware
  Vec3<Num> direction_or_position;  // unit vector towards the light, or the light's position
  Num reference_distance;           // point lights: d_ref, the distance to the object's centre
  Rgb<Num> intensity;               // normalised so that the irradiance never exceeds 1
};

template <class Num>
struct SamplerConfig {
  std::vector<SamplerLight<Num>> lights;
  Num one_minus_f0;  // 1 - F0, in formats.fresnel
  SamplerFormats formats;
  Rom<Num> rsqrt_seeds;
};

// `coverage` holds V_l for every light, in formats.coverage.
template <class Num>
Rgb<Num> irradiance_at(const StlEntry<Num>& entry, const Num* coverage, const SamplerConfig<Num>& config) {
  const SamplerFormats& f = config.formats;
  const Num zero = constant<Num>(0.0, f.irradiance);
  Rgb<Num> irradiance{zero, zero, zero};
  for (std::size_t l = 0; l < config.lights.size(); ++l) {
    const SamplerLight<Num>& light = config.lights[l];
    Vec3<Num> towards = light.direction_or_position;
    Num falloff = constant<Num>(1.0, f.falloff);
    if (light.is_point) {
      // d in the lights' format: only as wide as its range and the precision 1/d needs, so that
      // its square is few partial products (x_in carries the accumulator's position bits).
      const Vec3<Num> d = {quantize(light.direction_or_position.x - entry.position.x, f.light_position),
                           quantize(light.direction_or_position.y - entry.position.y, f.light_position),
                           quantize(light.direction_or_position.z - entry.position.z, f.light_position)};
      const Num inv_distance = rsqrt(quantize(dot(d, d), f.distance2), f.rsqrt, config.rsqrt_seeds);
      towards = {quantize(d.x * inv_distance, f.normal), quantize(d.y * inv_distance, f.normal),
                 quantize(d.z * inv_distance, f.normal)};
      // (d_ref / d)^2 rather than 1 / d^2: the intensity carries 1 / d_ref^2, so both factors
      // stay near 1 whatever the light's distance.
      const Num ratio = quantize(inv_distance * light.reference_distance, f.distance_ratio);
      falloff = quantize(ratio * ratio, f.falloff);
    }
    const Num cos_theta = quantize(dot(entry.normal, towards), f.cos);
    const Num ft = schlick_transmittance(cos_theta, config.one_minus_f0, f.fresnel);
    const Num lit_weight = quantize(ft * max(cos_theta, constant<Num>(0.0, f.cos)), f.weight);
    const Num weight = quantize(lit_weight * coverage[l], f.weight);
    for (int c = 0; c < 3; ++c) {
      const Num term = quantize(quantize(light.intensity[c] * falloff, f.light_term) * weight, f.irradiance);
      irradiance[c] = quantize(irradiance[c] + term, f.irradiance);
    }
  }
  return irradiance;
}

// Streams `count` STL entries (each followed on `coverage` by its V_l of every light) to
// irradiance samples.
template <class Num>
void sampler(Stream<StlEntry<Num>>& stl, Stream<Num>& coverage, Stream<IrradianceSample<Num>>& out, std::size_t count,
             const SamplerConfig<Num>& config) {
  std::vector<Num> entry_coverage(config.lights.size());
  for (std::size_t i = 0; i < count; ++i) {
    const StlEntry<Num> entry = stl.read();
    for (Num& v : entry_coverage) v = coverage.read();
    out.write({entry.position, irradiance_at(entry, entry_coverage.data(), config), entry.area});
  }
}

}  // namespace hls
