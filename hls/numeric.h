// The numeric vocabulary the kernels are written in. Kernels are templates over a number type
// `Num`; every operation they use beyond + - * and comparisons is a free function here, so a
// second number type (the fixed-point type of the bit-accurate C-simulation, or a tracing type
// that records the operations) only has to provide the same overloads.
//
// For `float` (the paper's algorithm in float, "float" mode) the operations are the IEEE ones.
#pragma once

#include <cmath>
#include <cstdint>

namespace hls {

// Data-independent choice: hardware evaluates both sides and multiplexes (no branch).
template <class T>
inline T select(bool condition, const T& if_true, const T& if_false) {
  return condition ? if_true : if_false;
}

inline float max(float a, float b) { return a > b ? a : b; }
inline float min(float a, float b) { return a < b ? a : b; }
inline float sqrt(float x) { return std::sqrt(x); }
// 1/sqrt(x); zero for x <= 0 so that a degenerate distance never produces Inf or NaN.
inline float rsqrt(float x) { return x > 0.0f ? 1.0f / std::sqrt(x) : 0.0f; }
// 1/x; zero for x <= 0 (callers only divide by non-negative squared distances).
inline float reciprocal(float x) { return x > 0.0f ? 1.0f / x : 0.0f; }

// Table address floor(x) for x >= 0, saturated to `limit` (one past the last entry), so that
// out-of-range and non-finite inputs map to the "beyond the table" address.
inline uint32_t table_address(float x, uint32_t limit) {
  if (!(x >= 0.0f)) return limit;  // also catches NaN
  if (x >= static_cast<float>(limit)) return limit;
  return static_cast<uint32_t>(x);
}

template <class Num>
struct Vec3 {
  Num x{}, y{}, z{};
};

template <class Num>
inline Vec3<Num> operator-(const Vec3<Num>& a, const Vec3<Num>& b) {
  return {a.x - b.x, a.y - b.y, a.z - b.z};
}
template <class Num>
inline Num dot(const Vec3<Num>& a, const Vec3<Num>& b) {
  return a.x * b.x + a.y * b.y + a.z * b.z;
}

// One value per colour channel (R, G, B).
template <class Num>
struct Rgb {
  Num r{}, g{}, b{};
};

template <class Num>
inline Rgb<Num> operator+(const Rgb<Num>& a, const Rgb<Num>& b) {
  return {a.r + b.r, a.g + b.g, a.b + b.b};
}
template <class Num>
inline Rgb<Num> operator*(const Rgb<Num>& a, const Rgb<Num>& b) {
  return {a.r * b.r, a.g * b.g, a.b * b.b};
}
template <class Num>
inline Rgb<Num> scale(const Rgb<Num>& a, const Num& s) {
  return {a.r * s, a.g * s, a.b * s};
}
template <class Num>
inline Num max_channel(const Rgb<Num>& a) {
  return max(a.r, max(a.g, a.b));
}

}  // namespace hls
