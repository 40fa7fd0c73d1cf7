// Rd ROM kernel (paper 3.2): the dipole diffuse reflectance Rd(r) as a table of RGB words.
// The input is the squared distance r^2 (normalised units); the address mapping is a property of
// the design (TableMapping):
//   Radius:           a = sqrt(r^2) * size / r_max          (the paper's; a square root per read)
//   RadiusSquared:    a = r^2 * size / r_max^2              (no root; coarse bins near r = 0)
//   LogRadiusSquared: 2^m bins per octave of r^2 / r_max^2  (no root; fine bins near r = 0)
// Addresses at or beyond the table read zero. With interpolation (Radius and RadiusSquared),
// the words are Rd at the bins' lower edges and the fraction of a weighs two adjacent words;
// without, each word is Rd's area-weighted mean over its bin. The contents are computed on the
// host in double (host/physics/dipole.h) as fractions of a per-channel scale, applied after the sum.
#pragma once

#include "hls/kernels/formats.h"
#include "hls/numeric.h"
#include "hls/rom.h"

#include <cstdint>

namespace hls {

// What the address unit hands the table: the word address, the next one (interpolation), and
// the interpolation weight. `Index` is uint32_t, or a traced index when recording.
template <class Num, class Index>
struct RdAddress {
  Index lower;
  Index upper;
  Num weight;
};

template <class Num>
struct RdRom {
  TableMapping mapping = TableMapping::Radius;
  bool interpolate = false;
  int log_mantissa_bits = 6;  // LogRadiusSquared: 2^m bins per octave
  Num address_scale;          // size / r_max, size / r_max^2 or 1 / r_max^2 by the mapping
  Rom<Rgb<scalar_t<Num>>> table;  // scalar words also for a SIMD Num (read by a gather)
  RdRomFormats formats;

  // The address unit: r^2 to the table address by the mapping.
  HLS_INLINE auto address_of(const Num& distance2) const {
    const uint32_t size = table.size();
    const Num no_weight = constant<Num>(0.0, formats.fraction);
    if (mapping == TableMapping::LogRadiusSquared) {
      const int octaves = static_cast<int>(size >> log_mantissa_bits);
      const Num q = quantize(distance2 * address_scale, formats.log_argument);
      const auto address = log2_address(q, log_mantissa_bits, -octaves, octaves);
      return RdAddress<Num, decltype(address)>{address, address, no_weight};
    }
    const Num a = mapping == TableMapping::Radius
                      ? quantize(sqrt(distance2, formats.radius) * address_scale, formats.address)
                      : quantize(distance2 * address_scale, formats.address);
    const auto address = linear_address(a, size);
    if (!interpolate) return RdAddress<Num, decltype(address)>{address, address, no_weight};
    return RdAddress<Num, decltype(address)>{address, address + 1, fractional_part(a, formats.fraction)};
  }

  // The table unit: one word per channel, or two blended by the weight.
  template <class Index>
  HLS_INLINE Rgb<Num> read(const RdAddress<Num, Index>& address) const {
    const Rgb<Num> lower = table.read(address.lower);
    if (!interpolate) return lower;
    const Rgb<Num> upper = table.read(address.upper);
    Rgb<Num> value;
    for (int c = 0; c < 3; ++c) value[c] = quantize(lower[c] + address.weight * (upper[c] - lower[c]), formats.entry);
    return value;
  }

  HLS_INLINE Rgb<Num> lookup(const Num& distance2) const { return read(address_of(distance2)); }
};

}  // namespace hls
