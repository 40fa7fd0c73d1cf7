// Image error against a yardstick image, over every pixel and channel.
#pragma once

#include "host/support/image_io.h"

#include <nlohmann/json.hpp>

namespace sss {

struct ImageError {
  double rmse = 0.0;      // sqrt(mean((test - ref)^2))
  double rel_rmse = 0.0;  // rmse / sqrt(mean(ref^2))
  double psnr_db = 0.0;   // 20 log10(peak / rmse), peak = largest reference value; +inf when equal
  double max_abs = 0.0;   // max |test - ref|
  // Per-pixel relative error |test - ref| / ref over the (pixel, channel) values whose reference is
  // above 1 % of the reference's peak: structured error (a dot per sample, a blotch) that the
  // RMSE averages away shows in its upper percentiles.
  double rel_p50 = 0.0, rel_p99 = 0.0, rel_max = 0.0;
  std::size_t rel_values = 0;  // how many values those percentiles are over
};

ImageError image_error(const Image& test, const Image& reference);
nlohmann::json to_json(const ImageError& error);

// The q-quantile (0 <= q <= 1) of `values` by nearest rank; 0 for none.
double quantile(std::vector<double> values, double q);

}  // namespace sss
