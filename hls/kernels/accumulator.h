// Accumulator kernel (pass 2, eqs. (1) and (2)): for each pixel record, walk the whole ASL from
// the first to the last entry, B += (E * area) * Rd(|x_out - x_in|), then
//   L_sss = Ft(eta, cos phi) / pi * B   (per channel, times the Rd table's channel scale).
// The lanes process lanes x slots pixels against one ASL entry read at a time (the entry is
// broadcast); each pixel still sums the entries in ASL order, so the result does not depend on them.
// `RdSource` is the Rd ROM (hls::RdRom) in hardware; anything with the same lookup(r^2) can stand
// in for it, which is how the host measures what the table saves over evaluating Rd directly.
#pragma once

#include "hls/kernels/formats.h"
#include "hls/kernels/fresnel.h"
#include "hls/kernels/records.h"
#include "hls/pipeline/schedule.h"
#include "hls/stream.h"

#include <algorithm>
#include <cstddef>
#include <vector>

namespace hls {

template <class Num>
struct AccumulatorConfig {
  Num one_minus_f0;       // in formats.fresnel
  Rgb<Num> channel_scale; // the Rd table's per-channel scale / pi, in formats.channel_scale
  AccumulatorFormats formats;
};

// One cycle of one lane, in three units: the squared distance |x_out - x_in|^2, the Rd lookup,
// and B += flux * Rd.
template <class Num>
HLS_INLINE Num distance_squared(const Vec3<Num>& x_out, const Vec3<Num>& x_in, const AccumulatorFormats& f) {
  const Vec3<Num> d = x_out - x_in;
  return quantize(dot(d, d), f.distance2);
}
template <class Num>
HLS_INLINE void multiply_accumulate(Rgb<Num>& b, const Rgb<Num>& flux, const Rgb<Num>& reflectance,
                                    const AccumulatorFormats& f) {
  for (int c = 0; c < 3; ++c) b[c] = quantize(b[c] + flux[c] * reflectance[c], f.sum);
}
template <class Num, class RdSource>
HLS_INLINE void accumulate(Rgb<Num>& b, const Vec3<Num>& x_out, const AslEntry<Num>& entry, const RdSource& rd,
                           const AccumulatorFormats& f) {
  multiply_accumulate(b, entry.flux, rd.lookup(distance_squared(x_out, entry.position, f)), f);
}

// L_sss from the finished sum: Ft(cos phi) / pi * scale * B.
template <class Num>
Rgb<Num> subsurface_output(const Rgb<Num>& b, const Num& cos_phi, const AccumulatorConfig<Num>& config) {
  const AccumulatorFormats& f = config.formats;
  const Num ft = schlick_transmittance(cos_phi, config.one_minus_f0, f.fresnel);
  Rgb<Num> radiance;
  for (int c = 0; c < 3; ++c)
    radiance[c] = quantize(quantize(quantize(b[c], f.sum_out) * config.channel_scale[c], f.radiance) * ft, f.radiance);
  return radiance;
}

// Streams `count` pixel records to their subsurface radiance in the top level's order
// (hls/pipeline/schedule.h): groups of lanes x slots pixels, each ASL entry issued to every slot
// of every lane. Each pixel sums the entries in ASL order, so the result does not depend on the
// lanes or the slots. `Asl` is the ASL RAM: size() entries, asl[i] an AslEntry<Num> (a
// std::vector, or a view that broadcasts scalar entries to SIMD lanes, host/accel/simd_accumulator.h).
template <class Num, class Asl, class RdSource, class Top = pipeline::TopConfig>
void accumulator(Stream<PixelRecord<Num>>& pixels, Stream<Rgb<Num>>& out, std::size_t count,
                 const Asl& asl, const RdSource& rd, const AccumulatorConfig<Num>& config,
                 const Top& top = {}) {
  const Num zero = constant<Num>(0.0, config.formats.sum);
  auto group = pipeline::group_storage<PixelRecord<Num>>(top);
  auto sums = pipeline::group_storage<Rgb<Num>>(top);
  pipeline::for_each_group(count, top, [&](std::size_t, std::size_t active) {
    for (std::size_t p = 0; p < active; ++p) {
      group[p] = pixels.read();
      sums[p] = {zero, zero, zero};
    }
    // (Inlined, so that the C-simulation keeps a lane's state in registers across the entries.)
    pipeline::for_each_issue(active, asl.size(), top, [&](std::size_t entry, std::size_t p) __attribute__((always_inline)) {
      accumulate(sums[p], group[p].position, asl[entry], rd, config.formats);
    });
    for (std::size_t p = 0; p < active; ++p) out.write(subsurface_output(sums[p], group[p].cos_phi, config));
  });
}

}  // namespace hls
