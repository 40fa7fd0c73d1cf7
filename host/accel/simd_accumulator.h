// Float mode's pass 2 on SIMD registers: the accumulator kernel itself (hls::accumulator,
// hls/kernels/accumulator.h) instantiated with hls::SimdFloat, one pixel per SIMD lane. The ASL
// entries are broadcast to every lane, as the top level broadcasts an entry to its lanes, and
// kSimdSlots registers of pixels take each entry in turn (the top's slots), so that an entry is
// read from memory once for all of them. Each pixel still sums the entries in ASL order with the
// scalar float operations, so the result has the bits of hls::accumulator<float>.
#pragma once

#include "hls/kernels/accumulator.h"
#include "hls/simd.h"

#include <algorithm>
#include <vector>

namespace sss {

inline constexpr int kSimdSlots = 2;

// The ASL RAM as the SIMD kernel reads it: an entry's scalar words broadcast to every lane as it
// is read, as the top level broadcasts an entry to its lanes (24 bytes of memory an entry, not a
// register's width per word).
struct BroadcastAsl {
  const std::vector<hls::AslEntry<float>>& entries;
  std::size_t size() const { return entries.size(); }
  hls::AslEntry<hls::SimdFloat> operator[](std::size_t i) const {
    const hls::AslEntry<float>& e = entries[i];
    return {{hls::SimdFloat(e.position.x), hls::SimdFloat(e.position.y), hls::SimdFloat(e.position.z)},
            {hls::SimdFloat(e.flux.r), hls::SimdFloat(e.flux.g), hls::SimdFloat(e.flux.b)}};
  }
};

// The pixels [begin, end) through hls::accumulator<hls::SimdFloat> into out[begin, end). The
// last register is filled up with copies of the last pixel, whose extra results are dropped.
inline void simd_accumulate(const std::vector<hls::PixelRecord<float>>& records, std::size_t begin, std::size_t end,
                            const std::vector<hls::AslEntry<float>>& asl, const hls::RdRom<hls::SimdFloat>& rom,
                            const hls::AccumulatorConfig<hls::SimdFloat>& config, std::vector<hls::Rgb<float>>& out) {
  constexpr std::size_t W = hls::SimdFloat::kLanes;
  const std::size_t registers = (end - begin + W - 1) / W;
  hls::Stream<hls::PixelRecord<hls::SimdFloat>> pixels("pixels");
  for (std::size_t r = 0; r < registers; ++r) {
    alignas(64) float x[W], y[W], z[W], cos_phi[W];
    for (std::size_t lane = 0; lane < W; ++lane) {
      const hls::PixelRecord<float>& p = records[std::min(begin + r * W + lane, end - 1)];
      x[lane] = p.position.x, y[lane] = p.position.y, z[lane] = p.position.z, cos_phi[lane] = p.cos_phi;
    }
    using Register = hls::SimdFloat::Register;
    pixels.write({{hls::SimdFloat(Register::load_aligned(x)), hls::SimdFloat(Register::load_aligned(y)),
                   hls::SimdFloat(Register::load_aligned(z))},
                  hls::SimdFloat(Register::load_aligned(cos_phi))});
  }
  hls::Stream<hls::Rgb<hls::SimdFloat>> radiance("l_sss");
  hls::accumulator(pixels, radiance, registers, BroadcastAsl{asl}, rom, config, hls::pipeline::FixedTopConfig<1, kSimdSlots>{});
  for (std::size_t r = 0; r < registers; ++r) {
    const hls::Rgb<hls::SimdFloat> value = radiance.read();
    alignas(64) float channel[3][W];
    for (int c = 0; c < 3; ++c) value[c].v.store_aligned(channel[c]);
    for (std::size_t lane = 0; lane < W && begin + r * W + lane < end; ++lane)
      out[begin + r * W + lane] = {channel[0][lane], channel[1][lane], channel[2][lane]};
  }
}

}  // namespace sss
