// Images through OpenImageIO: linear float RGB in, EXR (data) or 8-bit sRGB PNG (people) out.
// Files are written to a temporary name and renamed, so a failed write never leaves a
// half-written image under the final name.
#pragma once

#include <glm/glm.hpp>

#include <string>
#include <vector>

namespace sss {

struct Image {
  int width = 0, height = 0;
  std::vector<glm::vec3> pixels;  // row-major, top row first, linear radiance

  Image() = default;
  Image(int w, int h, glm::vec3 fill = glm::vec3(0.0f)) : width(w), height(h), pixels(static_cast<std::size_t>(w) * h, fill) {}
};

void write_exr(const Image& image, const std::string& path);
// Linear values times `exposure`, clamped to [0, 1], sRGB-encoded, 8 bits.
void write_png(const Image& image, const std::string& path, float exposure);
Image read_image(const std::string& path);

// |a - b| per pixel (largest channel), mapped through a perceptual colour ramp
// (black - blue - green - yellow - red - white) with `full_scale` at the red end: the paper's
// Fig. 4 difference image, in false colour.
Image false_colour_difference(const Image& a, const Image& b, float full_scale);

}  // namespace sss
