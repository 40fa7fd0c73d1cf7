// Fixed-point numbers for the bit-accurate C-simulation, with formats chosen at run time (from a
// precision profile) so that a sweep over widths needs no recompilation.
//
// Bit-exact semantics (the one place they are written down; hls/numeric.h gives the float
// counterparts of the same operations):
//
// * A Format is (width W, fraction bits F, signed S, quantisation, overflow). A value in it is an
//   integer raw in [-2^(W-1), 2^(W-1) - 1] (signed) or [0, 2^W - 1] (unsigned), meaning
//   raw * 2^-F. F may exceed W or be negative. W <= 62.
// * Arithmetic never rounds and never overflows: the result format is wide enough for any
//   operands of the operand formats (as in hardware, where the adder or multiplier is as wide as
//   its result).
//     a + b:  F = max(Fa, Fb), integer bits I = max(Ia', Ib') + 1, signed if either is;
//     a - b:  the same, always signed;   -a: signed, I = Ia' + 1;
//     a * b:  F = Fa + Fb, W = Wa + Wb (+1 when exactly one is signed), signed if either is;
//   where Ix' = Ix + 1 for an unsigned operand of a signed result (its zero extension). A result
//   wider than 62 bits is a design error: std::logic_error naming the widths.
// * Comparisons are exact. select(c, a, b) and max/min return the union format of a and b.
// * quantize(x, format) is the only operation that loses information, and the only one that can
//   overflow. Quantisation: Truncate drops the low bits (rounds towards minus infinity, the cheap
//   hardware choice); RoundHalfUp adds half an LSB of the target first (ties towards plus
//   infinity). Overflow, after quantisation: Saturate clamps to the nearest representable
//   value; Wrap keeps the low W bits (two's complement). Either way the event is counted in the
//   format's SaturationCounter, so it is reported, never silent.
// * sqrt(x, format): floor of the exact square root of x (x <= 0 gives 0), then the overflow rule.
// * Conversion from double (host constants and inputs): the quantisation rule on v * 2^F, then
//   the overflow rule; NaN converts to 0 and counts as an overflow event.
// * fractional_part(x, format): x - floor(x), then the quantisation rule.
// * linear_address(x, limit): floor(x) for 0 <= x < limit, otherwise limit ("beyond the table").
// * log2_address(x, ...): see hls/numeric.h; computed from the position of the leading one bit.
#pragma once

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdint>
#include <stdexcept>
#include <string>

// Forces inlining of the small hot operations: the C-simulation's speed depends on it.
#define HLS_INLINE __attribute__((always_inline)) inline

namespace hls {

enum class Quantization : uint8_t { Truncate, RoundHalfUp };
enum class Overflow : uint8_t { Saturate, Wrap };

// Overflow events of one quantisation point (one named signal of a kernel).
struct SaturationCounter {
  std::atomic<uint64_t> events{0};
};

constexpr int kMaxFixedWidth = 62;

struct Format {
  int width = 32;
  int frac = 16;
  bool is_signed = true;
  Quantization quantization = Quantization::RoundHalfUp;
  Overflow overflow = Overflow::Saturate;
  SaturationCounter* counter = nullptr;  // may be null (events then go uncounted: tests only)

  int int_bits() const { return width - frac; }
  int64_t max_raw() const { return is_signed ? (int64_t{1} << (width - 1)) - 1 : (int64_t{1} << width) - 1; }
  int64_t min_raw() const { return is_signed ? -(int64_t{1} << (width - 1)) : 0; }
  double lsb() const { return std::ldexp(1.0, -frac); }
  double max_value() const { return std::ldexp(static_cast<double>(max_raw()), -frac); }
  double min_value() const { return std::ldexp(static_cast<double>(min_raw()), -frac); }
};

// The format of an exact intermediate: what the arithmetic rules below compute. Shared by
// hls::Fixed (which computes values) and hls::Traced (which records the computation).
struct Shape {
  int width = 1;
  int frac = 0;
  bool is_signed = false;
  int int_bits() const { return width - frac; }
  bool operator==(const Shape&) const = default;
};

namespace fixed_detail {

[[noreturn, gnu::cold, gnu::noinline]] inline void throw_too_wide(int width, const char* op) {
  throw std::logic_error(std::string("fixed-point ") + op + " needs " + std::to_string(width) + " bits, more than " +
                         std::to_string(kMaxFixedWidth) + ": quantize an operand first");
}

HLS_INLINE int checked_width(int width, const char* op) {
  if (width > kMaxFixedWidth) [[unlikely]]
    throw_too_wide(width, op);
  return std::max(width, 1);
}

// Integer bits of x inside a result that is signed when `result_signed`.
HLS_INLINE int extended_int_bits(const Shape& x, bool result_signed) { return x.int_bits() + (result_signed && !x.is_signed); }

}  // namespace fixed_detail

HLS_INLINE Shape sum_shape(const Shape& a, const Shape& b) {
  const bool s = a.is_signed || b.is_signed;
  const int frac = std::max(a.frac, b.frac);
  const int int_bits = std::max(fixed_detail::extended_int_bits(a, s), fixed_detail::extended_int_bits(b, s)) + 1;
  return {fixed_detail::checked_width(int_bits + frac, "sum"), frac, s};
}
HLS_INLINE Shape difference_shape(const Shape& a, const Shape& b) {
  const int frac = std::max(a.frac, b.frac);
  const int int_bits = std::max(fixed_detail::extended_int_bits(a, true), fixed_detail::extended_int_bits(b, true)) + 1;
  return {fixed_detail::checked_width(int_bits + frac, "difference"), frac, true};
}
HLS_INLINE Shape negation_shape(const Shape& a) { return {fixed_detail::checked_width(a.width + 1, "negation"), a.frac, true}; }
HLS_INLINE Shape product_shape(const Shape& a, const Shape& b) {
  const bool mixed = a.is_signed != b.is_signed;
  return {fixed_detail::checked_width(a.width + b.width + (mixed ? 1 : 0), "product"), a.frac + b.frac,
          a.is_signed || b.is_signed};
}
// The smallest format holding both a and b exactly (select, max, min, comparisons).
HLS_INLINE Shape union_shape(const Shape& a, const Shape& b) {
  const bool s = a.is_signed || b.is_signed;
  const int frac = std::max(a.frac, b.frac);
  const int int_bits = std::max(fixed_detail::extended_int_bits(a, s), fixed_detail::extended_int_bits(b, s));
  return {fixed_detail::checked_width(int_bits + frac, "union"), frac, s};
}
inline Shape shape_of(const Format& f) { return {f.width, f.frac, f.is_signed}; }

class Fixed {
 public:
  Fixed() = default;  // zero
  Fixed(int64_t raw, int width, int frac, bool is_signed)
      : raw_(raw), width_(static_cast<int8_t>(width)), frac_(static_cast<int16_t>(frac)), signed_(is_signed) {}
  Fixed(int64_t raw, const Shape& shape) : Fixed(raw, shape.width, shape.frac, shape.is_signed) {}

  int64_t raw() const { return raw_; }
  int width() const { return width_; }
  int frac() const { return frac_; }
  bool is_signed() const { return signed_; }
  int int_bits() const { return width_ - frac_; }
  Shape shape() const { return {width_, frac_, signed_}; }
  double to_double() const { return std::ldexp(static_cast<double>(raw_), -frac_); }
  explicit operator float() const { return static_cast<float>(to_double()); }

 private:
  int64_t raw_ = 0;
  int8_t width_ = 1;
  int16_t frac_ = 0;
  bool signed_ = false;
};

namespace fixed_detail {

HLS_INLINE int64_t aligned(const Fixed& x, int frac) { return x.raw() << (frac - x.frac()); }


inline int64_t clamp_or_wrap(__int128 value, const Format& format) {
  const int64_t hi = format.max_raw(), lo = format.min_raw();
  if (value >= lo && value <= hi) return static_cast<int64_t>(value);
  if (format.counter) format.counter->events.fetch_add(1, std::memory_order_relaxed);
  if (format.overflow == Overflow::Saturate) return value > hi ? hi : lo;
  const unsigned __int128 mask = (static_cast<unsigned __int128>(1) << format.width) - 1;
  unsigned __int128 bits = static_cast<unsigned __int128>(value) & mask;
  if (format.is_signed && (bits >> (format.width - 1)) & 1) bits |= ~mask;  // sign-extend
  return static_cast<int64_t>(static_cast<__int128>(bits));
}

// raw * 2^-shift with the format's quantisation (shift > 0 drops bits).
inline __int128 requantized(__int128 raw, int shift, Quantization quantization) {
  if (shift <= 0) return raw << std::min(-shift, 64);
  if (shift >= 126) return quantization == Quantization::RoundHalfUp ? 0 : (raw < 0 ? -1 : 0);
  if (quantization == Quantization::RoundHalfUp) raw += static_cast<__int128>(1) << (shift - 1);
  return raw >> shift;  // arithmetic: floor
}

}  // namespace fixed_detail

HLS_INLINE Fixed operator+(const Fixed& a, const Fixed& b) {
  const Shape shape = sum_shape(a.shape(), b.shape());
  return {fixed_detail::aligned(a, shape.frac) + fixed_detail::aligned(b, shape.frac), shape};
}

HLS_INLINE Fixed operator-(const Fixed& a, const Fixed& b) {
  const Shape shape = difference_shape(a.shape(), b.shape());
  return {fixed_detail::aligned(a, shape.frac) - fixed_detail::aligned(b, shape.frac), shape};
}

HLS_INLINE Fixed operator-(const Fixed& a) { return {-a.raw(), negation_shape(a.shape())}; }

HLS_INLINE Fixed operator*(const Fixed& a, const Fixed& b) { return {a.raw() * b.raw(), product_shape(a.shape(), b.shape())}; }

HLS_INLINE bool operator<(const Fixed& a, const Fixed& b) {
  const int frac = std::max(a.frac(), b.frac());
  return fixed_detail::aligned(a, frac) < fixed_detail::aligned(b, frac);
}
inline bool operator>(const Fixed& a, const Fixed& b) { return b < a; }
inline bool operator<=(const Fixed& a, const Fixed& b) { return !(b < a); }
inline bool operator>=(const Fixed& a, const Fixed& b) { return !(a < b); }
inline bool operator==(const Fixed& a, const Fixed& b) { return !(a < b) && !(b < a); }

HLS_INLINE Fixed select(bool condition, const Fixed& if_true, const Fixed& if_false) {
  const Shape shape = union_shape(if_true.shape(), if_false.shape());
  return {fixed_detail::aligned(condition ? if_true : if_false, shape.frac), shape};
}
inline Fixed max(const Fixed& a, const Fixed& b) { return select(a < b, b, a); }
inline Fixed min(const Fixed& a, const Fixed& b) { return select(a < b, a, b); }

HLS_INLINE Fixed quantize(const Fixed& x, const Format& format) {
  const int shift = x.frac() - format.frac;
  if (shift > 0 && shift < 63) {
    // The common case, dropping fraction bits, fits 64 bits: |raw| < 2^62 and half an LSB < 2^61.
    const int64_t half = format.quantization == Quantization::RoundHalfUp ? int64_t{1} << (shift - 1) : 0;
    const int64_t value = (x.raw() + half) >> shift;
    if (value >= format.min_raw() && value <= format.max_raw()) return {value, format.width, format.frac, format.is_signed};
  }
  const __int128 value = fixed_detail::requantized(x.raw(), shift, format.quantization);
  return {fixed_detail::clamp_or_wrap(value, format), format.width, format.frac, format.is_signed};
}

inline Fixed fixed_from_double(double value, const Format& format) {
  if (std::isnan(value)) {
    if (format.counter) format.counter->events.fetch_add(1, std::memory_order_relaxed);
    return {0, format.width, format.frac, format.is_signed};
  }
  const double scaled = std::ldexp(value, format.frac);
  const double rounded = format.quantization == Quantization::Truncate ? std::floor(scaled) : std::floor(scaled + 0.5);
  const double limit = std::ldexp(1.0, 100);  // beyond any format: saturates or wraps below
  const __int128 raw = static_cast<__int128>(std::clamp(rounded, -limit, limit));
  return {fixed_detail::clamp_or_wrap(raw, format), format.width, format.frac, format.is_signed};
}

namespace fixed_detail {

// sqrt's result raw is floor(sqrt(raw * 2^(2 F_out - F_in))): the exponent is made even and
// non-negative by shifting the radicand (`left` or `right`), exact while it fits 126 bits; an
// even remainder beyond 60 bits shifts the root instead (`root_shift`).
struct SqrtScaling {
  int left = 0;
  int right = 0;
  int root_shift = 0;
};
HLS_INLINE SqrtScaling sqrt_scaling(int from_frac, int to_frac) {
  const int shift = 2 * to_frac - from_frac;
  if (shift < 0) return {0, std::min(-shift, 127), 0};
  const int now = shift <= 60 ? shift : 60 - (shift & 1);  // leaves an even remainder
  return {now, 0, (shift - now) / 2};
}

// The exact integer floor of the square root of n < 2^63: a double estimate, corrected until
// root^2 <= n < (root + 1)^2 (root < 2^31.5, so root^2 fits). The conversions go through
// int64_t, which x86-64 does in one instruction (unsigned ones take a branch).
HLS_INLINE uint64_t floor_sqrt(uint64_t n) {
  uint64_t r = static_cast<uint64_t>(static_cast<int64_t>(std::sqrt(static_cast<double>(static_cast<int64_t>(n)))));
  while (r * r > n) --r;
  while ((r + 1) * (r + 1) <= n) ++r;
  return r;
}

}  // namespace fixed_detail

// floor(sqrt(x)) in `format`; x <= 0 gives 0.
HLS_INLINE Fixed sqrt(const Fixed& x, const Format& format) {
  if (x.raw() <= 0) return {0, format.width, format.frac, format.is_signed};
  const fixed_detail::SqrtScaling scaling = fixed_detail::sqrt_scaling(x.frac(), format.frac);
  unsigned __int128 radicand = static_cast<unsigned __int128>(x.raw());
  radicand = scaling.right > 0 ? radicand >> scaling.right : radicand << scaling.left;
  unsigned __int128 root;
  if (radicand < (static_cast<unsigned __int128>(1) << 63)) {
    root = fixed_detail::floor_sqrt(static_cast<uint64_t>(radicand));  // the usual case
  } else {
    // A long-double estimate (64-bit mantissa), corrected the same way.
    root = static_cast<unsigned __int128>(std::sqrt(static_cast<long double>(radicand)));
    while (root * root > radicand) --root;
    while ((root + 1) * (root + 1) <= radicand) ++root;
  }
  const __int128 value = static_cast<__int128>(root) << scaling.root_shift;
  return {fixed_detail::clamp_or_wrap(value, format), format.width, format.frac, format.is_signed};
}

HLS_INLINE uint32_t linear_address(const Fixed& x, uint32_t limit) {
  if (x.raw() < 0) return limit;
  const int64_t integer = x.frac() >= 0 ? (x.frac() >= 63 ? 0 : x.raw() >> x.frac()) : x.raw() << -x.frac();
  return integer >= static_cast<int64_t>(limit) ? limit : static_cast<uint32_t>(integer);
}

// x - floor(x) in `format` (the fraction bits of x, then the quantisation rule).
HLS_INLINE Fixed fractional_part(const Fixed& x, const Format& format) {
  if (x.frac() <= 0) return {0, format.width, format.frac, format.is_signed};
  const int64_t bits = x.frac() >= 63 ? x.raw() : x.raw() & ((int64_t{1} << x.frac()) - 1);
  return quantize(Fixed(bits, x.frac() + 1, x.frac(), false), format);
}

// Position of the leading one of x's value as a power of two, floor(log2 x), and the next
// `mantissa_bits` bits below it; x must be > 0.
inline void leading_one(const Fixed& x, int mantissa_bits, int& exponent, uint32_t& mantissa) {
  const uint64_t raw = static_cast<uint64_t>(x.raw());
  const int msb = 63 - __builtin_clzll(raw);
  exponent = msb - x.frac();
  const uint64_t below = raw & ((uint64_t{1} << msb) - 1);
  mantissa = static_cast<uint32_t>(msb >= mantissa_bits ? below >> (msb - mantissa_bits) : below << (mantissa_bits - msb));
}

}  // namespace hls
