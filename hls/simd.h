// hls::SimdFloat: the kernels' float arithmetic on a SIMD register, one pixel per SIMD lane, for
// the C-simulation's float mode (the same kernel source as every other number type, hls/numeric.h).
//
// Each operation is the IEEE single-precision one the scalar `float` overloads perform, lane by
// lane (sqrt is correctly rounded, no product is fused into a sum: the build passes
// -ffp-contract=off), so a pixel's result has the same bits whether it went through `float` or
// through a lane of SimdFloat. The Rd ROM's words stay scalar (hls::scalar_t), and a read with a
// SimdIndex reads a word per lane (read_rows). The register width is the widest the build
// targets (CMake SSS_ARCH: 8 lanes for AVX2, 16 for AVX-512), through xsimd (Debian libxsimd-dev).
#pragma once

#include "hls/numeric.h"

#include <xsimd/xsimd.hpp>

#include <cstdint>
#include <span>
#include <type_traits>
#include <vector>

namespace hls {

struct SimdFloat {
  using Register = xsimd::batch<float>;
  static constexpr std::size_t kLanes = Register::size;
  Register v = Register(0.0f);  // (braces would take {0.0f} as a one-element list, not a broadcast)

  SimdFloat() = default;
  explicit SimdFloat(Register r) : v(r) {}
  explicit SimdFloat(float broadcast) : v(broadcast) {}
};

// Table addresses, one per lane.
struct SimdIndex {
  xsimd::batch<int32_t> v;
};

inline SimdFloat operator+(const SimdFloat& a, const SimdFloat& b) { return SimdFloat(a.v + b.v); }
inline SimdFloat operator-(const SimdFloat& a, const SimdFloat& b) { return SimdFloat(a.v - b.v); }
inline SimdFloat operator*(const SimdFloat& a, const SimdFloat& b) { return SimdFloat(a.v * b.v); }
inline SimdIndex operator+(const SimdIndex& a, uint32_t b) { return {a.v + static_cast<int32_t>(b)}; }

template <>
struct Scalar<SimdFloat> {
  using type = float;
};

template <>
inline SimdFloat constant<SimdFloat>(double value, const Format&) {
  return SimdFloat(static_cast<float>(value));
}

inline SimdFloat quantize(const SimdFloat& x, const Format&) { return x; }
// As sqrt(float): 0 for x <= 0 and for NaN. On x86 max(x, 0) is already that (maxps returns its
// second operand, +0, when the first is NaN or a zero), one instruction for the compare and select.
inline SimdFloat sqrt(const SimdFloat& x, const Format&) {
#if defined(__x86_64__)
  return SimdFloat(xsimd::sqrt(xsimd::max(x.v, SimdFloat::Register(0.0f))));
#else
  return SimdFloat(xsimd::select(x.v > 0.0f, xsimd::sqrt(x.v), SimdFloat::Register(0.0f)));
#endif
}
inline SimdFloat max(const SimdFloat& a, const SimdFloat& b) { return SimdFloat(xsimd::select(a.v > b.v, a.v, b.v)); }
inline SimdFloat min(const SimdFloat& a, const SimdFloat& b) { return SimdFloat(xsimd::select(a.v < b.v, a.v, b.v)); }
inline SimdFloat fractional_part(const SimdFloat& x, const Format&) { return SimdFloat(x.v - xsimd::floor(x.v)); }

// As linear_address(float): truncation, and `limit` for a negative, too large or NaN address.
inline SimdIndex linear_address(const SimdFloat& x, uint32_t limit) {
  const auto inside = (x.v >= 0.0f) & (x.v < static_cast<float>(limit));
  const xsimd::batch<int32_t> truncated = xsimd::to_int(x.v);
  return {xsimd::select(xsimd::bool_cast(inside), truncated,
                        xsimd::batch<int32_t>(static_cast<int32_t>(limit)))};
}

// As log2_address(float): the exponent and leading mantissa bits read from the IEEE fields
// (what frexp gives for a normal number; subnormals lie far below any table's first octave).
inline SimdIndex log2_address(const SimdFloat& x, int mantissa_bits, int first_exponent, int octaves) {
  using Int = xsimd::batch<int32_t>;
  const Int bits = xsimd::bitwise_cast<Int>(x.v);
  const Int exponent = ((bits >> 23) & Int(255)) - Int(127);
  const Int mantissa = (bits & Int((1 << 23) - 1)) >> (23 - mantissa_bits);
  const Int address = ((exponent - Int(first_exponent)) << mantissa_bits) | mantissa;
  const Int limit(octaves << mantissa_bits);
  const auto positive = xsimd::bool_cast(x.v > 0.0f);
  const Int bounded = xsimd::select(exponent < Int(first_exponent), Int(0),
                                    xsimd::select(exponent >= Int(first_exponent + octaves), limit, address));
  return {xsimd::select(positive, bounded, Int(0))};
}

// The RGB words at `offset` (in floats) of every lane, a register per channel.
#if defined(__AVX512F__)
// With AVX-512: a gather a channel (measured as fast as the SoA anchor on an Intel machine).
inline Rgb<SimdFloat> read_rows(const float* packed, const xsimd::batch<int32_t>& offset) {
  static_assert(SimdFloat::kLanes == 16);
  Rgb<SimdFloat> value;
  for (int c = 0; c < 3; ++c) value[c] = SimdFloat(_mm512_i32gather_ps(offset, packed + c, 4));
  return value;
}
#elif defined(__AVX2__)
// With AVX2: each lane's word as one 16-byte load (its three floats and one beyond, dropped), the
// eight rows transposed into a register per channel. Three hardware gathers cost more than this
// on AMD's Zen cores (GCC's generic tuning does not emit them either).
inline Rgb<SimdFloat> read_rows(const float* packed, const xsimd::batch<int32_t>& offset) {
  static_assert(SimdFloat::kLanes == 8);
  alignas(32) int32_t at[8];
  offset.store_aligned(at);
  auto rows = [&](int low, int high) {  // lane `low` in the lower half, lane `high` in the upper
    return _mm256_insertf128_ps(_mm256_castps128_ps256(_mm_loadu_ps(packed + at[low])), _mm_loadu_ps(packed + at[high]), 1);
  };
  const __m256 rows04 = rows(0, 4), rows15 = rows(1, 5), rows26 = rows(2, 6), rows37 = rows(3, 7);
  const __m256 rg01 = _mm256_unpacklo_ps(rows04, rows15);  // r0 r1 g0 g1 | r4 r5 g4 g5
  const __m256 b01 = _mm256_unpackhi_ps(rows04, rows15);   // b0 b1 -- -- | b4 b5 -- --
  const __m256 rg23 = _mm256_unpacklo_ps(rows26, rows37);
  const __m256 b23 = _mm256_unpackhi_ps(rows26, rows37);
  return {SimdFloat(_mm256_shuffle_ps(rg01, rg23, _MM_SHUFFLE(1, 0, 1, 0))),
          SimdFloat(_mm256_shuffle_ps(rg01, rg23, _MM_SHUFFLE(3, 2, 3, 2))),
          SimdFloat(_mm256_shuffle_ps(b01, b23, _MM_SHUFFLE(1, 0, 1, 0)))};
}
#else
inline Rgb<SimdFloat> read_rows(const float* packed, const xsimd::batch<int32_t>& offset) {
  alignas(64) int32_t at[SimdFloat::kLanes];
  alignas(64) float value[3][SimdFloat::kLanes];
  offset.store_aligned(at);
  for (std::size_t lane = 0; lane < SimdFloat::kLanes; ++lane)
    for (int c = 0; c < 3; ++c) value[c][lane] = packed[at[lane] + c];
  return {SimdFloat(SimdFloat::Register::load_aligned(value[0])), SimdFloat(SimdFloat::Register::load_aligned(value[1])),
          SimdFloat(SimdFloat::Register::load_aligned(value[2]))};
}
#endif

// A ROM read in every lane (hls/rom.h keeps the word read beyond the end after the last one, and
// a spare word after that, so that a row read at any address stays inside the ROM's storage): an
// address clamped to that word, then the words read.
inline Rgb<SimdFloat> rom_read(std::span<const Rgb<float>> words_then_beyond, const SimdIndex& address) {
  // The words read as packed floats (r, g, b, r, g, b, ...).
  static_assert(sizeof(Rgb<float>) == 3 * sizeof(float) && std::is_standard_layout_v<Rgb<float>>);
  using Int = xsimd::batch<int32_t>;
  using Unsigned = xsimd::batch<uint32_t>;
  // Unsigned, so that a negative address (which neither address function gives) reads beyond too.
  const Unsigned beyond(static_cast<uint32_t>(words_then_beyond.size() - 1));
  const Int clamped = xsimd::bitwise_cast<Int>(xsimd::min(xsimd::bitwise_cast<Unsigned>(address.v), beyond));
  const Int offset = (clamped << 1) + clamped;  // 3 floats a word (a shift and an add: a 32-bit multiply is slow)
  return read_rows(reinterpret_cast<const float*>(words_then_beyond.data()), offset);
}

}  // namespace hls
