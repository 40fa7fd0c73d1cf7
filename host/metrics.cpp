#include "host/metrics.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

namespace sss {

ImageError image_error(const Image& test, const Image& reference) {
  if (test.width != reference.width || test.height != reference.height)
    throw std::runtime_error("cannot compare a " + std::to_string(test.width) + "x" + std::to_string(test.height) +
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
  return error;
}

nlohmann::json to_json(const ImageError& error) {
  // JSON has no infinity: identical images report psnr_db as null.
  nlohmann::json psnr = std::isfinite(error.psnr_db) ? nlohmann::json(error.psnr_db) : nlohmann::json(nullptr);
  return {{"rmse", error.rmse}, {"rel_rmse", error.rel_rmse}, {"psnr_db", psnr}, {"max_abs", error.max_abs}};
}

}  // namespace sss
