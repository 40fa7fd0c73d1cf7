// The formats of every quantisation point of the kernels, grouped per kernel. They come from a
// precision profile (data/profiles/*.json, read by host/accel/profile.h); float mode passes the same
// structures and ignores them (quantize is the identity for float).
//
// All kernel quantities are normalised by the host (host/accel/kernel_pipeline.h, PipelineRegisters) so that their ranges
// do not depend on the scene's units: positions in half-extents of the object ([-1, 1]),
// irradiance as a fraction of the largest possible one ([0, 1]), areas as multiples of the mean
// sample area, Rd table words as fractions of a per-channel scale ([0, 1)).
#pragma once

#include "hls/fixed.h"

#include <cstdint>

namespace hls {

// 1/sqrt(x) as a seed from a ROM indexed piecewise-logarithmically (2^seed_mantissa_bits bins
// per octave over [2^first_exponent, 2^(first_exponent + octaves))), refined by Newton steps
// y <- y (3 - x y y) / 2, evaluated as x*y first (about sqrt(x)), then times y (about 1), so
// that no intermediate needs the dynamic range of y^2. Inputs outside the range start from the
// first or last bin's seed.
struct RsqrtConfig {
  int seed_mantissa_bits = 4;
  int first_exponent = -20;
  int octaves = 32;
  int newton_steps = 2;
  Format estimate;  // y, the seed and every Newton iterate
  Format root;      // x * y, about sqrt(x)
  Format unity;     // x * y * y and 3/2 - x y y / 2, about 1
  Format result;    // the returned 1/sqrt(x)
};

struct SamplerFormats {
  Format position;        // x_in, normalised
  Format normal;          // N_in and directional-light directions (unit vectors)
  Format light_position;  // point lights and their offsets p_light - x_in, normalised (may lie outside the object)
  Format intensity;       // light intensity, normalised so that E <= 1
  Format distance2;       // |p_light - x_in|^2
  Format inv_distance;    // 1 / |p_light - x_in|
  Format distance_ratio;  // d_ref / d, d_ref the light's distance to the object's centre
  Format falloff;         // (d_ref / d)^2
  Format cos;             // N . w
  Format fresnel;         // Schlick terms and Ft
  Format weight;          // Ft * cos
  Format light_term;      // intensity * falloff
  Format irradiance;      // E per channel
  Format coverage;        // the fraction of an STL entry's area that sees a light, from the host
  RsqrtConfig rsqrt;
};

struct CompactorFormats {
  Format area;  // sample area / mean sample area
  Format flux;  // E * area: the ASL word
};

enum class TableMapping : uint8_t {
  Radius,          // address = r * size / r_max (the paper's; needs a square root)
  RadiusSquared,   // address = r^2 * size / r_max^2 (no square root; coarse near r = 0)
  LogRadiusSquared // 2^m bins per octave of r^2 / r_max^2 (no square root; fine near r = 0)
};

struct RdRomFormats {
  Format radius;        // r = sqrt(r^2), for TableMapping::Radius
  Format address;       // the scaled address with its fraction (the interpolation weight)
  Format log_argument;  // r^2 / r_max^2, for TableMapping::LogRadiusSquared
  Format fraction;  // interpolation weight in [0, 1)
  Format entry;     // a table word: unsigned, a fraction of the channel's scale
};

struct AccumulatorFormats {
  Format position;      // x_out (same range as x_in)
  Format distance2;     // |x_out - x_in|^2
  Format sum;           // B per channel, the accumulator register
  Format sum_out;       // B as it leaves the accumulator, before the output scale
  Format channel_scale; // per-channel constant: table scale / pi
  Format cos;           // cos phi
  Format fresnel;       // Schlick terms and Ft(cos phi)
  Format radiance;      // L_sss per channel, normalised
};

struct KernelFormats {
  SamplerFormats sampler;
  CompactorFormats compactor;
  RdRomFormats rd_rom;
  AccumulatorFormats accumulator;
};

}  // namespace hls
