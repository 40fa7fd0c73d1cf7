// The error metrics on images with a known planted error.
#include "host/support/metrics.h"

#include <catch2/catch.hpp>

#include <cmath>

using namespace sss;

namespace {

Image flat(int size, float value) { return Image(size, size, glm::vec3(value)); }

}  // namespace

TEST_CASE("metrics: identical images have no error", "[metrics]") {
  const ImageError e = image_error(flat(8, 0.5f), flat(8, 0.5f));
  CHECK(e.rmse == 0.0);
  CHECK(e.rel_p50 == 0.0);
  CHECK(e.rel_p99 == 0.0);
  CHECK(e.rel_max == 0.0);
  CHECK(std::isinf(e.psnr_db));
  CHECK(e.rel_values == 8 * 8 * 3);
}

TEST_CASE("metrics: a bias of 2 % everywhere is 2 % at every percentile", "[metrics]") {
  const ImageError e = image_error(flat(10, 1.02f), flat(10, 1.0f));
  CHECK(e.rel_p50 == Approx(0.02).epsilon(1e-5));
  CHECK(e.rel_p99 == Approx(0.02).epsilon(1e-5));
  CHECK(e.rel_max == Approx(0.02).epsilon(1e-5));
  CHECK(e.rel_rmse == Approx(0.02).epsilon(1e-5));
}

TEST_CASE("metrics: one planted dot shows in the maximum, not in the RMSE or the median", "[metrics]") {
  Image test = flat(100, 1.0f);
  test.pixels[4321] = glm::vec3(1.5f);  // +50 % at one pixel of 10,000
  const ImageError e = image_error(test, flat(100, 1.0f));
  CHECK(e.rel_max == Approx(0.5));
  CHECK(e.rel_p50 == 0.0);
  CHECK(e.rel_p99 == 0.0);  // 3 of 30,000 values
  CHECK(e.rel_rmse == Approx(0.5 / 100.0).epsilon(1e-4));
}

TEST_CASE("metrics: a dot pattern on 2 % of the pixels moves the 99th percentile", "[metrics]") {
  Image test = flat(100, 1.0f);
  for (int i = 0; i < 10000; i += 50) test.pixels[i] = glm::vec3(1.3f);  // 200 dots of +30 %
  const ImageError e = image_error(test, flat(100, 1.0f));
  CHECK(e.rel_p99 == Approx(0.3).epsilon(1e-5));
  CHECK(e.rel_p50 == 0.0);
}

TEST_CASE("metrics: percentiles count only values above 1 % of the reference's peak", "[metrics]") {
  Image reference = flat(10, 1.0f), test = flat(10, 1.0f);
  reference.pixels[0] = glm::vec3(0.005f);  // dark: 0.5 % of the peak
  test.pixels[0] = glm::vec3(0.05f);        // ten times off, but not counted
  const ImageError e = image_error(test, reference);
  CHECK(e.rel_values == 99 * 3);
  CHECK(e.rel_max == 0.0);
  CHECK(e.max_abs == Approx(0.045));
}

TEST_CASE("metrics: quantile by nearest rank", "[metrics]") {
  const std::vector<double> values = {5, 1, 4, 2, 3};
  CHECK(quantile(values, 0.0) == 1);
  CHECK(quantile(values, 0.5) == 3);
  CHECK(quantile(values, 0.99) == 5);
  CHECK(quantile(values, 1.0) == 5);
  CHECK(quantile({}, 0.5) == 0.0);
}
