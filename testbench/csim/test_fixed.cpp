// hls::Fixed against its documented semantics (hls/fixed.h), checked with exact double
// arithmetic on values small enough for doubles to hold exactly: a second implementation.
#include "hls/fixed.h"
#include "hls/math.h"
#include "hls/numeric.h"

#include <catch2/catch.hpp>

#include <cmath>
#include <random>

using hls::Fixed;
using hls::Format;

namespace {

Format format(int int_bits, int frac, bool is_signed, hls::Quantization q = hls::Quantization::RoundHalfUp,
              hls::Overflow o = hls::Overflow::Saturate, hls::SaturationCounter* counter = nullptr) {
  Format f;
  f.width = int_bits + frac;
  f.frac = frac;
  f.is_signed = is_signed;
  f.quantization = q;
  f.overflow = o;
  f.counter = counter;
  return f;
}

// The documented rule in doubles: quantise v * 2^F, then saturate or wrap into W bits.
double expected_quantize(double v, const Format& f) {
  const double scaled = std::ldexp(v, f.frac);
  double raw = f.quantization == hls::Quantization::Truncate ? std::floor(scaled) : std::floor(scaled + 0.5);
  const double lo = static_cast<double>(f.min_raw()), hi = static_cast<double>(f.max_raw());
  if (raw < lo || raw > hi) {
    if (f.overflow == hls::Overflow::Saturate) {
      raw = std::clamp(raw, lo, hi);
    } else {
      const double span = std::ldexp(1.0, f.width);
      raw = std::fmod(std::fmod(raw - lo, span) + span, span) + lo;
    }
  }
  return std::ldexp(raw, -f.frac);
}

}  // namespace

TEST_CASE("fixed: quantisation and overflow follow the documented rule", "[fixed]") {
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> value(-300.0, 300.0);
  for (auto q : {hls::Quantization::Truncate, hls::Quantization::RoundHalfUp})
    for (auto o : {hls::Overflow::Saturate, hls::Overflow::Wrap})
      for (bool s : {true, false}) {
        hls::SaturationCounter counter;
        const Format source = format(12, 20, true), target = format(6, 7, s, q, o, &counter);
        int overflows = 0;
        for (int i = 0; i < 5000; ++i) {
          const Fixed x = hls::fixed_from_double(value(rng), source);
          const double v = x.to_double();
          const double exact = std::ldexp(std::floor(std::ldexp(v, target.frac) + (q == hls::Quantization::Truncate ? 0.0 : 0.5)), -target.frac);
          overflows += exact > target.max_value() || exact < target.min_value();
          INFO("value " << v << " signed " << s);
          REQUIRE(hls::quantize(x, target).to_double() == expected_quantize(v, target));
        }
        CHECK(counter.events == static_cast<uint64_t>(overflows));  // every overflow is counted
        CHECK(overflows > 0);
      }
}

TEST_CASE("fixed: sums, differences and products are exact in their full-precision formats", "[fixed]") {
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> value(-8.0, 8.0);
  const Format fa = format(4, 13, true), fb = format(5, 9, false);
  for (int i = 0; i < 5000; ++i) {
    const Fixed a = hls::fixed_from_double(value(rng), fa), b = hls::fixed_from_double(std::abs(value(rng)), fb);
    REQUIRE((a + b).to_double() == a.to_double() + b.to_double());
    REQUIRE((a - b).to_double() == a.to_double() - b.to_double());
    REQUIRE((b - a).to_double() == b.to_double() - a.to_double());
    REQUIRE((a * b).to_double() == a.to_double() * b.to_double());
    REQUIRE((-a).to_double() == -a.to_double());
    REQUIRE((a < b) == (a.to_double() < b.to_double()));
    REQUIRE(hls::max(a, b).to_double() == std::max(a.to_double(), b.to_double()));
  }
  // Widths: the sum of a signed Q4.13 and an unsigned Q5.9 needs 5 + 1 (zero extension) + 1
  // integer bits and 13 fraction bits; their product 17 + 14 + 1 bits.
  const Fixed a = hls::fixed_from_double(1.0, fa), b = hls::fixed_from_double(1.0, fb);
  CHECK((a + b).width() == 7 + 13);
  CHECK((a * b).width() == 17 + 14 + 1);
  CHECK((a * b).frac() == 13 + 9);
}

TEST_CASE("fixed: a result wider than 62 bits is refused, naming the operation", "[fixed]") {
  const Format wide = format(10, 30, true);
  const Fixed x = hls::fixed_from_double(1.0, wide);
  REQUIRE_THROWS_WITH(x * x, Catch::Contains("product needs 80 bits"));
}

TEST_CASE("fixed: sqrt is the exact floor of the square root", "[fixed]") {
  const Format in = format(8, 24, false), out = format(4, 20, false);
  std::mt19937_64 rng(3);
  for (int i = 0; i < 20000; ++i) {
    const Fixed x(static_cast<int64_t>(rng() % (uint64_t{1} << 32)), in.width, in.frac, false);
    const int64_t root = hls::sqrt(x, out).raw();
    // root = floor(sqrt(raw * 2^(2*20 - 24))): check root^2 <= raw * 2^16 < (root + 1)^2 in integers.
    const unsigned __int128 radicand = static_cast<unsigned __int128>(x.raw()) << 16;
    REQUIRE(static_cast<unsigned __int128>(root) * root <= radicand);
    REQUIRE(static_cast<unsigned __int128>(root + 1) * (root + 1) > radicand);
  }
  CHECK(hls::sqrt(Fixed(-5, 8, 0, true), out).raw() == 0);
}

TEST_CASE("fixed: NaN and huge inputs saturate and are counted", "[fixed]") {
  hls::SaturationCounter counter;
  const Format f = format(2, 10, true, hls::Quantization::RoundHalfUp, hls::Overflow::Saturate, &counter);
  CHECK(hls::fixed_from_double(NAN, f).raw() == 0);
  CHECK(hls::fixed_from_double(1e300, f).raw() == f.max_raw());
  CHECK(hls::fixed_from_double(-INFINITY, f).raw() == f.min_raw());
  CHECK(counter.events == 3);
}

TEST_CASE("fixed: table addresses and the fraction of an address", "[fixed]") {
  const Format a = format(12, 8, false);
  CHECK(hls::linear_address(hls::fixed_from_double(5.75, a), 16) == 5);
  CHECK(hls::linear_address(hls::fixed_from_double(16.0, a), 16) == 16);   // beyond the table
  CHECK(hls::fractional_part(hls::fixed_from_double(5.75, a), format(0, 8, false)).to_double() == 0.75);
  // 0.375 = 1.5 * 2^-2: octave -2 (first -4, so index 2), mantissa .5 -> bin 2 of 4.
  CHECK(hls::log2_address(hls::fixed_from_double(0.375, a), 2, -4, 4) == (2u << 2 | 2u));
  CHECK(hls::log2_address(0.375f, 2, -4, 4) == (2u << 2 | 2u));
  CHECK(hls::log2_address(hls::fixed_from_double(0.0, a), 2, -4, 4) == 0u);
  CHECK(hls::log2_address(hls::fixed_from_double(1.0, a), 2, -4, 4) == 16u);  // at the top: beyond
}

TEST_CASE("fixed: rsqrt by ROM seed and Newton steps, error against 1/sqrt", "[fixed]") {
  // Each Newton step squares the relative error (e' = 1.5 e^2 to first order); a seed from 16
  // bins per octave starts within 2^-5.5, so two steps leave 1.5 (1.5 e0^2)^2. To that the
  // quantisation adds, relative to y = 1/sqrt(x): half the LSB of x*y (about sqrt(x)) over
  // sqrt(x), the LSB of the unity terms, the LSB of y over y, counted twice (two steps), and
  // the result's rounding.
  hls::RsqrtConfig config;
  config.estimate = format(11, 19, false);
  config.root = format(7, 21, false);
  config.unity = format(3, 24, true);
  config.result = format(11, 19, false);
  const hls::Rom<Fixed> seeds = hls::make_rsqrt_seed_rom<Fixed>(config);
  const Format in = format(12, 20, false);
  double worst = 0.0;
  for (double x = 1e-5; x < 3000.0; x *= 1.013) {
    const Fixed fx = hls::fixed_from_double(x, in);
    const double exact = 1.0 / std::sqrt(fx.to_double());
    const double got = hls::rsqrt(fx, config, seeds).to_double();
    const double e0 = std::pow(2.0, -5.5);
    const double root = std::sqrt(fx.to_double());
    const double relative = 1.5 * std::pow(1.5 * e0 * e0, 2.0) +
                            2.0 * (0.5 * config.root.lsb() / root + config.unity.lsb() + config.estimate.lsb() * root);
    const double bound = exact * relative + config.result.lsb();
    INFO("x " << x);
    REQUIRE(std::abs(got - exact) <= bound);
    worst = std::max(worst, std::abs(got - exact) / exact);
  }
  CHECK(worst < 1e-4);
}
