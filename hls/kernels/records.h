// The records that flow between the kernels (one struct per stream element).
#pragma once

#include "hls/numeric.h"

#include <cstdint>

namespace hls {

// Sampling Target List entry (paper 2.2): a sampling point x_in, its normal N_in and the
// surface area it stands for (relative to the mean sample area), so that B does not depend on
// how many samples are taken.
template <class Num>
struct StlEntry {
  Vec3<Num> position;
  Vec3<Num> normal;
  Num area;
};

// Sampler output: x_in with its irradiance E(x_in) per channel, eq. (3).
template <class Num>
struct IrradianceSample {
  Vec3<Num> position;
  Rgb<Num> irradiance;
  Num area;
};

// Adaptive Sampling List entry: x_in and the power E * area it sends into the material.
template <class Num>
struct AslEntry {
  Vec3<Num> position;
  Rgb<Num> flux;
};

// Rendered point x_out with cos(phi) = N_out . w_out (paper Fig. 2).
template <class Num>
struct PixelRecord {
  Vec3<Num> position;
  Num cos_phi;
};

}  // namespace hls
