// Hardware-friendly elementary functions, written once in the kernel vocabulary.
#pragma once

#include "hls/kernels/formats.h"
#include "hls/numeric.h"
#include "hls/rom.h"

#include <cmath>
#include <vector>

namespace hls {

// The seed ROM of rsqrt: 1/sqrt at the geometric centre of each bin, computed in double.
template <class Num>
Rom<Num> make_rsqrt_seed_rom(const RsqrtConfig& config) {
  std::vector<Num> words;
  const int per_octave = 1 << config.seed_mantissa_bits;
  for (int octave = 0; octave < config.octaves; ++octave)
    for (int m = 0; m < per_octave; ++m) {
      const double lo = std::ldexp(1.0 + double(m) / per_octave, config.first_exponent + octave);
      const double hi = std::ldexp(1.0 + double(m + 1) / per_octave, config.first_exponent + octave);
      words.push_back(constant<Num>(1.0 / std::sqrt(std::sqrt(lo * hi)), config.estimate));
    }
  // Beyond the last octave: the last bin's seed (Newton then converges only slowly, and the
  // result saturates in its format, which is counted).
  const Num last = words.back();
  return Rom<Num>(std::move(words), last);
}

// 1/sqrt(x) for x > 0: ROM seed, then Newton steps y <- y (3/2 - (x y) y / 2), each quantised.
template <class Num>
Num rsqrt(const Num& x, const RsqrtConfig& config, const Rom<Num>& seeds) {
  const auto address = log2_address(x, config.seed_mantissa_bits, config.first_exponent, config.octaves);
  Num y = seeds.read(address);
  const Num three_halves = constant<Num>(1.5, config.unity);
  const Num half = constant<Num>(0.5, config.unity);
  for (int step = 0; step < config.newton_steps; ++step) {
    const Num xy = quantize(x * y, config.root);
    const Num xyy = quantize(xy * y, config.unity);
    y = quantize(y * quantize(three_halves - xyy * half, config.unity), config.estimate);
  }
  return quantize(y, config.result);
}

}  // namespace hls
