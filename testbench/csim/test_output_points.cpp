// Fewer output points (host/render/output_points.h): pass 2 evaluates a grid of pixels and the
// host interpolates B between them. At stride 1 nothing changes; a constant B is reproduced
// exactly at any stride (the weights sum to one and Ft is divided out and multiplied back in);
// the evaluated points are the grid's visible pixels plus the pixels no corner serves.
#include "test_support.h"

#include "hls/kernels/fresnel.h"
#include "host/render/output_points.h"

#include <catch2/catch.hpp>

using namespace sss;

namespace {

PreparedFrame frame_at(int stride, int size) {
  return prepare_frame(test::edited_scene("default", [&](nlohmann::json& s) {
    s["camera"]["width"] = size, s["camera"]["height"] = size;
    s["algorithm"]["output_stride"] = stride;
  }));
}

}  // namespace

TEST_CASE("output points: stride 1 evaluates every visible pixel and changes no value", "[output_points]") {
  const PreparedFrame frame = frame_at(1, 48);
  const OutputPoints points = choose_output_points(frame);
  REQUIRE(points.evaluated.size() == frame.pixels.size());
  std::vector<glm::vec3> values;
  for (std::size_t p = 0; p < frame.pixels.size(); ++p) values.push_back(glm::vec3(0.1f * p, 1.0f, 3.0f));
  CHECK(interpolate_output(points, values) == values);
}

TEST_CASE("output points: a constant B is reproduced at every pixel, whatever the stride", "[output_points]") {
  for (const int stride : {2, 3, 5}) {
    const PreparedFrame frame = frame_at(stride, 64);
    const OutputPoints points = choose_output_points(frame);
    INFO("stride " << stride);
    CHECK(points.evaluated.size() < frame.pixels.size());
    // Every visible pixel on the grid is evaluated.
    for (std::size_t p = 0; p < frame.pixels.size(); ++p) {
      const uint32_t x = frame.pixels[p].pixel % 64, y = frame.pixels[p].pixel / 64;
      if (x % stride == 0 && y % stride == 0)
        CHECK(std::binary_search(points.evaluated.begin(), points.evaluated.end(), p));
    }
    // L_sss = Ft(cos phi) / pi * B with B the same everywhere (eq. 1).
    const float one_minus_f0 = static_cast<float>(1.0 - hls::schlick_f0(frame.scene.material.eta));
    auto l_sss = [&](std::size_t p) {
      const PixelHit& hit = frame.pixels[p];
      return glm::vec3(0.25f, 0.5f, 1.0f) * hls::schlick_transmittance(glm::dot(hit.normal, hit.view), one_minus_f0, hls::Format{});
    };
    std::vector<glm::vec3> evaluated;
    for (std::size_t p : points.evaluated) evaluated.push_back(l_sss(p));
    const std::vector<glm::vec3> all = interpolate_output(points, evaluated);
    REQUIRE(all.size() == frame.pixels.size());
    for (std::size_t p = 0; p < all.size(); ++p)
      for (int c = 0; c < 3; ++c) CHECK(all[p][c] == Approx(l_sss(p)[c]).epsilon(1e-5).margin(1e-7));
  }
}

TEST_CASE("output points: the render reports them and interpolates within the SSS term's own smoothness", "[output_points]") {
  auto render = [](int stride) {
    return test::render_builtin("default", Mode::Float, [&](nlohmann::json& s) {
      s["camera"]["width"] = 96, s["camera"]["height"] = 96;
      s["algorithm"]["output_stride"] = stride;
    });
  };
  const RenderedFrame all = render(1), some = render(2);
  CHECK(all.output_points["evaluated"] == all.output_points["visible"]);
  CHECK(some.output_points["evaluated"].get<int>() < some.output_points["visible"].get<int>() / 3);
  // The interpolation error is second order in the stride over the scale the term varies on;
  // at 96x96 the default scene's marble spans several pixels per mean free path.
  double error = 0.0, norm = 0.0;
  for (std::size_t i = 0; i < all.subsurface.pixels.size(); ++i) {
    const glm::vec3 d = some.subsurface.pixels[i] - all.subsurface.pixels[i];
    error += glm::dot(d, d), norm += glm::dot(all.subsurface.pixels[i], all.subsurface.pixels[i]);
  }
  CHECK(std::sqrt(error / norm) < 0.03);
}
