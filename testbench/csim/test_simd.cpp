// Float mode's pass 2 on SIMD registers (hls::SimdFloat, host/accel/simd_accumulator.h) against
// the same kernel a pixel at a time (hls::accumulator<float>): the same bits for every pixel, with
// each address mapping, interpolation, a table too short for the scene (addresses beyond it read
// zero), and pixel counts that leave the last register part empty.
#include "host/accel/kernel_pipeline.h"
#include "test_support.h"

#include <catch2/catch.hpp>

#include <bit>
#include <cmath>
#include <limits>

using namespace sss;

namespace {

std::size_t differing_bits(const SubsurfaceResult& a, const SubsurfaceResult& b) {
  REQUIRE(a.radiance.size() == b.radiance.size());
  std::size_t differing = 0;
  for (std::size_t p = 0; p < a.radiance.size(); ++p)
    for (int c = 0; c < 3; ++c)
      differing += std::bit_cast<uint32_t>(a.radiance[p][c]) != std::bit_cast<uint32_t>(b.radiance[p][c]);
  return differing;
}

}  // namespace

TEST_CASE("float pass 2 on SIMD registers gives the scalar kernel's bits", "[simd]") {
  struct Case {
    const char* name;
    test::SceneEdit edit;
  };
  const Case cases[] = {
      {"radius mapping", {}},
      {"squared radius, interpolated", [](nlohmann::json& s) { s["algorithm"]["table_mapping"] = "r2"; s["algorithm"]["table_interpolation"] = true; }},
      {"log r^2 mapping", [](nlohmann::json& s) { s["algorithm"]["table_mapping"] = "log_r2"; }},
      {"a table shorter than the scene", [](nlohmann::json& s) { s["algorithm"]["table_range_mm"] = 2.0; s["algorithm"]["table_size"] = 48; }},
  };
  for (const Case& c : cases)
    for (int size : {37, 64}) {  // 37 x 37 leaves the last register of a chunk part empty
      INFO(c.name << ", " << size << " x " << size);
      const Scene scene = test::edited_scene("default", [&](nlohmann::json& s) {
        s["camera"]["width"] = size;
        s["camera"]["height"] = size;
        if (c.edit) c.edit(s);
      });
      const PreparedFrame frame = prepare_frame(scene);
      PipelineSetup simd, scalar;
      scalar.simd = false;
      const SubsurfaceResult a = kernel_subsurface<float>(frame, simd), b = kernel_subsurface<float>(frame, scalar);
      REQUIRE(a.radiance.size() == frame.pixels.size());
      CHECK(differing_bits(a, b) == 0);
      double total = 0.0;
      for (const glm::vec3& r : a.radiance) total += r.r + r.g + r.b;
      CHECK(total > 0.0);  // the comparison is not of two black images
    }
}

TEST_CASE("SIMD table addresses are the scalar ones at the edges", "[simd]") {
  // Exact powers of two, their neighbours, zero, negatives, NaN, infinity and subnormals, lane by
  // lane against log2_address(float) and linear_address(float).
  std::vector<float> values = {0.0f, -0.0f, -1.0f, std::numeric_limits<float>::quiet_NaN(), std::numeric_limits<float>::infinity(),
                               std::numeric_limits<float>::denorm_min(), 1e-30f, 0.5f, 1.0f, 2.0f, 1023.0f, 1024.0f, 1024.5f};
  for (int e = -20; e <= 12; ++e)
    for (float f : {1.0f, 1.0f + 1.0f / 64, 1.5f, 2.0f - std::ldexp(1.0f, -23)}) {
      values.push_back(std::ldexp(f, e));
      values.push_back(std::nextafter(std::ldexp(f, e), 0.0f));
    }
  const std::size_t W = hls::SimdFloat::kLanes;
  while (values.size() % W) values.push_back(3.0f);
  for (std::size_t first = 0; first < values.size(); first += W) {
    alignas(64) float lanes[64];
    std::copy(values.begin() + first, values.begin() + first + W, lanes);
    const hls::SimdFloat x(hls::SimdFloat::Register::load_aligned(lanes));
    alignas(64) int32_t log_address[64], linear[64];
    hls::log2_address(x, 6, -16, 16).v.store_aligned(log_address);
    hls::linear_address(x, 1024).v.store_aligned(linear);
    for (std::size_t lane = 0; lane < W; ++lane) {
      const float v = lanes[lane];
      INFO("x = " << v);
      if (std::isfinite(v)) CHECK(static_cast<uint32_t>(log_address[lane]) == hls::log2_address(v, 6, -16, 16));
      CHECK(static_cast<uint32_t>(linear[lane]) == hls::linear_address(v, 1024));
    }
  }
}
