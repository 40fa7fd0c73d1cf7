// Accumulator kernel (pass 2, eqs. (1) and (2)): for each pixel record, walk the whole ASL from
// the first to the last entry, B += (E * area) * Rd(|x_out - x_in|), then
//   L_sss = Ft(eta, cos phi) / pi * B.
// `RdSource` is the Rd ROM (hls::RdRom) in hardware; anything with the same lookup(r) can stand
// in for it, which is how the host measures what the table saves over evaluating Rd directly.
#pragma once

#include "hls/kernels/fresnel.h"
#include "hls/kernels/rd_rom.h"
#include "hls/kernels/records.h"
#include "hls/stream.h"

#include <cstddef>
#include <vector>

namespace hls {

template <class Num>
struct AccumulatorConfig {
  Num fresnel_f0;
  Num inv_pi;
};

template <class Num, class RdSource>
Rgb<Num> subsurface_radiance(const PixelRecord<Num>& pixel, const std::vector<AslEntry<Num>>& asl,
                             const RdSource& rom, const AccumulatorConfig<Num>& config) {
  const Num zero(0.0f);
  Rgb<Num> b{zero, zero, zero};
  for (const AslEntry<Num>& entry : asl) {
    const Vec3<Num> d = pixel.position - entry.position;
    b = b + entry.flux * rom.lookup(sqrt(dot(d, d)));
  }
  return scale(b, schlick_transmittance(pixel.cos_phi, config.fresnel_f0) * config.inv_pi);
}

// Streams `count` pixel records to their subsurface radiance.
template <class Num, class RdSource>
void accumulator(Stream<PixelRecord<Num>>& pixels, Stream<Rgb<Num>>& out, std::size_t count,
                 const std::vector<AslEntry<Num>>& asl, const RdSource& rom,
                 const AccumulatorConfig<Num>& config) {
  for (std::size_t i = 0; i < count; ++i) out.write(subsurface_radiance(pixels.read(), asl, rom, config));
}

}  // namespace hls
