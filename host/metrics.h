// Image error against a yardstick image, over every pixel and channel.
#pragma once

#include "host/image_io.h"

#include <nlohmann/json.hpp>

namespace sss {

struct ImageError {
  double rmse = 0.0;      // sqrt(mean((test - ref)^2))
  double rel_rmse = 0.0;  // rmse / sqrt(mean(ref^2))
  double psnr_db = 0.0;   // 20 log10(peak / rmse), peak = largest reference value; +inf when equal
  double max_abs = 0.0;   // max |test - ref|
};

ImageError image_error(const Image& test, const Image& reference);
nlohmann::json to_json(const ImageError& error);

}  // namespace sss
