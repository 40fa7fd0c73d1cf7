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

// The largest channel value of any pixel.
float peak_value(const Image& image);

// The difference colour map, t in [0, 1] (clamped): perceptually ordered, dark to bright.
glm::vec3 difference_colour(float t);

// |a - b| per pixel (largest channel) through difference_colour, `full_scale` at the bright end:
// the paper's Fig. 4 difference image, in false colour.
Image false_colour_difference(const Image& a, const Image& b, float full_scale);

// The colour bar of a difference image (SVG, 0 to full_scale, with `label` under it).
void write_colour_bar_svg(const std::string& path, float full_scale, const std::string& label);

}  // namespace sss
