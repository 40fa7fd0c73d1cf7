#include "host/support/metrics.h"
#include "host/support/errors.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

namespace sss {

double quantile(std::vector<double> values, double q) {
  if (values.empty()) return 0.0;
  const std::size_t k = std::min(values.size() - 1, static_cast<std::size_t>(std::ceil(q * values.size())) - (q > 0.0));
  std::nth_element(values.begin(), values.begin() + static_cast<std::ptrdiff_t>(k), values.end());
  return values[k];
}

ImageError image_error(const Image& test, const Image& reference) {
  if (test.width != reference.width || test.height != reference.height)
    throw InputError("cannot compare a " + std::to_string(test.width) + "x" + std::to_string(test.height) +
                             " image with a " + std::to_string(reference.width) + "x" +
                             std::to_string(reference.height) + " one");
  double squared = 0.0, reference_squared = 0.0, peak = 0.0, max_abs = 0.0;
  for (std::size_t i = 0; i < test.pixels.size(); ++i)
    for (int c = 0; c < 3; ++c) {
      const double t = test.pixels[i][c], r = reference.pixels[i][c];
      squared += (t - r) * (t - r);
      reference_squared += r * r;
      peak = std::max(peak, r);
      max_abs = std::max(max_abs, std::abs(t - r));
    }
  const double count = 3.0 * std::max<std::size_t>(test.pixels.size(), 1);
  ImageError error;
  error.rmse = std::sqrt(squared / count);
  error.rel_rmse = reference_squared > 0.0 ? error.rmse / std::sqrt(reference_squared / count) : 0.0;
  error.psnr_db = error.rmse > 0.0 ? 20.0 * std::log10(peak / error.rmse) : std::numeric_limits<double>::infinity();
  error.max_abs = max_abs;
  std::vector<double> relative;
  for (std::size_t i = 0; i < test.pixels.size(); ++i)
    for (int c = 0; c < 3; ++c) {
      const double t = test.pixels[i][c], r = reference.pixels[i][c];
      if (r > 0.01 * peak) relative.push_back(std::abs(t - r) / r);
    }
  error.rel_values = relative.size();
  error.rel_p50 = quantile(relative, 0.5);
  error.rel_p99 = quantile(relative, 0.99);
  error.rel_max = relative.empty() ? 0.0 : *std::max_element(relative.begin(), relative.end());
  return error;
}

nlohmann::json to_json(const ImageError& error) {
  // JSON has no infinity: identical images report psnr_db as null.
  nlohmann::json psnr = std::isfinite(error.psnr_db) ? nlohmann::json(error.psnr_db) : nlohmann::json(nullptr);
  return {{"rmse", error.rmse},
          {"rel_rmse", error.rel_rmse},
          {"psnr_db", psnr},
          {"max_abs", error.max_abs},
          {"rel_error", {{"p50", error.rel_p50}, {"p99", error.rel_p99}, {"max", error.rel_max},
                         {"values", error.rel_values}, {"above_fraction_of_peak", 0.01}}}};
}

}  // namespace sss
