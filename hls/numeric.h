// The numeric vocabulary the kernels are written in. Kernels are templates over a number type
// `Num`; every operation they use beyond + - * and comparisons is a free function here, so a
// second number type (the fixed-point type of the bit-accurate C-simulation, or a tracing type
// that records the operations) only has to provide the same overloads.
//
// For `float` (the paper's algorithm in float, "float" mode) the operations are the IEEE ones and
// quantisation points are identities; for hls::Fixed they are defined in hls/fixed.h, which also
// states every operation's bit-exact semantics.
#pragma once

#include "hls/fixed.h"

#include <cmath>
#include <cstdint>

namespace hls {

// The number type of a ROM word for the kernel number type Num: Num itself, except for a SIMD
// type (hls/simd.h), whose tables stay scalar and are read by a gather.
template <class Num>
struct Scalar {
  using type = Num;
};
template <class Num>
using scalar_t = typename Scalar<Num>::type;

// A constant or host input converted to the kernel's number type in `format`.
template <class Num>
Num constant(double value, const Format& format);
template <>
inline float constant<float>(double value, const Format&) {
  return static_cast<float>(value);
}
template <>
inline Fixed constant<Fixed>(double value, const Format& format) {
  return fixed_from_double(value, format);
}

inline float quantize(float x, const Format&) { return x; }
inline float sqrt(float x, const Format&) { return x > 0.0f ? std::sqrt(x) : 0.0f; }
inline uint32_t linear_address(float x, uint32_t limit) {
  if (!(x >= 0.0f) || x >= static_cast<float>(limit)) return limit;  // also catches NaN
  return static_cast<uint32_t>(x);
}
inline float fractional_part(float x, const Format&) { return x - std::floor(x); }

// floor(log2 x) and the next `mantissa_bits` bits of x's mantissa; x must be > 0.
inline void leading_one(float x, int mantissa_bits, int& exponent, uint32_t& mantissa) {
  int e = 0;
  const float f = std::frexp(x, &e);  // x = f 2^e, f in [0.5, 1)
  exponent = e - 1;
  mantissa = static_cast<uint32_t>(std::ldexp(2.0f * f - 1.0f, mantissa_bits));
}

// Piecewise-logarithmic table address: 2^mantissa_bits bins per octave over the octaves
// [2^first_exponent, 2^(first_exponent + octaves)). Values below the first octave (zero
// included) share bin 0; values at or above the last octave map to
// limit = octaves << mantissa_bits, "beyond the table".
template <class Num>
uint32_t log2_address(const Num& x, int mantissa_bits, int first_exponent, int octaves) {
  const uint32_t limit = static_cast<uint32_t>(octaves) << mantissa_bits;
  if (!(x > Num{})) return 0;
  int exponent = 0;
  uint32_t mantissa = 0;
  leading_one(x, mantissa_bits, exponent, mantissa);
  if (exponent < first_exponent) return 0;
  if (exponent >= first_exponent + octaves) return limit;
  return (static_cast<uint32_t>(exponent - first_exponent) << mantissa_bits) | mantissa;
}

// Data-independent choice: hardware evaluates both sides and multiplexes (no branch).
template <class T>
inline T select(bool condition, const T& if_true, const T& if_false) {
  return condition ? if_true : if_false;
}

inline float max(float a, float b) { return a > b ? a : b; }
inline float min(float a, float b) { return a < b ? a : b; }

template <class Num>
struct Vec3 {
  Num x{}, y{}, z{};
};

template <class Num>
HLS_INLINE Vec3<Num> operator-(const Vec3<Num>& a, const Vec3<Num>& b) {
  return {a.x - b.x, a.y - b.y, a.z - b.z};
}
template <class Num>
HLS_INLINE Num dot(const Vec3<Num>& a, const Vec3<Num>& b) {
  return a.x * b.x + a.y * b.y + a.z * b.z;
}

// One value per colour channel (R, G, B).
template <class Num>
struct Rgb {
  Num r{}, g{}, b{};
  Num& operator[](int c) { return c == 0 ? r : c == 1 ? g : b; }
  const Num& operator[](int c) const { return c == 0 ? r : c == 1 ? g : b; }
};

template <class Num>
inline Num max_channel(const Rgb<Num>& a) {
  return max(a.r, max(a.g, a.b));
}

}  // namespace hls
