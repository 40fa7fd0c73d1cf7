#include "host/support/image_io.h"
#include "host/support/errors.h"
#include "host/support/files.h"
#include "host/support/provenance.h"

#include <OpenImageIO/imageio.h>

#include <unistd.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <sstream>
#include <stdexcept>

namespace sss {
namespace {

void write_pixels(const std::string& path, int width, int height, OIIO::TypeDesc type, const void* data) {
  const std::string temporary = partial_path(path);
  auto out = OIIO::ImageOutput::create(temporary);
  if (!out) throw std::runtime_error(path + ": cannot create an image writer: " + OIIO::geterror());
  OIIO::ImageSpec spec(width, height, 3, type);
  // Provenance as metadata (EXR header attributes, PNG text chunks): which build and command made it.
  spec.attribute("Software", "sss " + version() + " (commit " + commit() + ")");
  spec.attribute("sss:version", version());
  spec.attribute("sss:commit", commit());
  spec.attribute("sss:command_line", command_line());
  if (!out->open(temporary, spec) || !out->write_image(type, data) || !out->close()) {
    const std::string error = out->geterror();
    std::filesystem::remove(temporary);
    throw std::runtime_error(path + ": cannot write the image: " + error);
  }
  std::filesystem::rename(temporary, path);
}

float srgb_encode(float linear) {
  const float c = std::clamp(linear, 0.0f, 1.0f);
  return c <= 0.0031308f ? 12.92f * c : 1.055f * std::pow(c, 1.0f / 2.4f) - 0.055f;
}

}  // namespace

void write_exr(const Image& image, const std::string& path) {
  write_pixels(path, image.width, image.height, OIIO::TypeDesc::FLOAT, image.pixels.data());
}

void write_png(const Image& image, const std::string& path, float exposure) {
  std::vector<uint8_t> bytes(image.pixels.size() * 3);
  for (std::size_t i = 0; i < image.pixels.size(); ++i)
    for (int c = 0; c < 3; ++c)
      bytes[3 * i + c] = static_cast<uint8_t>(std::lround(255.0f * srgb_encode(image.pixels[i][c] * exposure)));
  write_pixels(path, image.width, image.height, OIIO::TypeDesc::UINT8, bytes.data());
}

Image read_image(const std::string& path) {
  auto in = OIIO::ImageInput::open(path);
  if (!in) throw InputError(path + ": cannot open the image: " + OIIO::geterror());
  const OIIO::ImageSpec& spec = in->spec();
  if (spec.nchannels < 3) throw InputError(path + ": expected an RGB image");
  Image image(spec.width, spec.height);
  if (!in->read_image(0, 0, 0, 3, OIIO::TypeDesc::FLOAT, image.pixels.data()))
    throw InputError(path + ": cannot read the image: " + in->geterror());
  return image;
}

glm::vec3 difference_colour(float t) {
  // Matplotlib's "inferno" (CC0) at 17 evenly spaced stops: its lightness rises monotonically, so
  // a larger difference always looks brighter, also in grey print and to colour-blind readers.
  static const std::array<glm::vec3, 17> stops = {
      glm::vec3(0.001f, 0.000f, 0.014f), glm::vec3(0.042f, 0.028f, 0.141f), glm::vec3(0.129f, 0.047f, 0.291f),
      glm::vec3(0.238f, 0.037f, 0.396f), glm::vec3(0.342f, 0.062f, 0.429f), glm::vec3(0.441f, 0.099f, 0.432f),
      glm::vec3(0.541f, 0.135f, 0.415f), glm::vec3(0.640f, 0.171f, 0.381f), glm::vec3(0.736f, 0.216f, 0.330f),
      glm::vec3(0.822f, 0.275f, 0.266f), glm::vec3(0.894f, 0.353f, 0.194f), glm::vec3(0.947f, 0.449f, 0.115f),
      glm::vec3(0.978f, 0.558f, 0.035f), glm::vec3(0.988f, 0.675f, 0.065f), glm::vec3(0.975f, 0.798f, 0.206f),
      glm::vec3(0.948f, 0.917f, 0.411f), glm::vec3(0.988f, 0.998f, 0.645f)};
  const float x = std::clamp(std::isfinite(t) ? t : 1.0f, 0.0f, 1.0f) * 16.0f;
  const int i = std::min(static_cast<int>(x), 15);
  return glm::mix(stops[i], stops[i + 1], x - i);
}

float peak_value(const Image& image) {
  float peak = 0.0f;
  for (glm::vec3 v : image.pixels) peak = std::max(peak, std::max(v.r, std::max(v.g, v.b)));
  return peak;
}

void write_colour_bar_svg(const std::string& path, float full_scale, const std::string& label) {
  std::ostringstream svg;
  svg << "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"460\" height=\"56\" font-family=\"sans-serif\" font-size=\"12\">\n"
      << "<defs><linearGradient id=\"map\">\n";
  for (int i = 0; i <= 16; ++i) {
    const glm::ivec3 c = glm::ivec3(glm::round(255.0f * difference_colour(i / 16.0f)));
    svg << "<stop offset=\"" << i / 16.0 << "\" stop-color=\"rgb(" << c.r << "," << c.g << "," << c.b << ")\"/>\n";
  }
  svg << "</linearGradient></defs>\n<rect x=\"30\" y=\"4\" width=\"400\" height=\"18\" fill=\"url(#map)\"/>\n";
  char value[32];
  for (int i = 0; i <= 4; ++i) {
    std::snprintf(value, sizeof value, "%.3g", full_scale * i / 4.0);
    svg << "<text x=\"" << 30 + 100 * i << "\" y=\"36\" text-anchor=\"middle\">" << value << (i == 4 ? "+" : "") << "</text>\n";
  }
  svg << "<text x=\"230\" y=\"52\" text-anchor=\"middle\">" << label << "</text>\n</svg>\n";
  write_text_file(path, svg.str());
}

Image false_colour_difference(const Image& a, const Image& b, float full_scale) {
  if (a.width != b.width || a.height != b.height) throw InputError("difference of images of different sizes");
  Image out(a.width, a.height);
  for (std::size_t i = 0; i < a.pixels.size(); ++i) {
    const glm::vec3 d = glm::abs(a.pixels[i] - b.pixels[i]);
    out.pixels[i] = difference_colour(std::max(d.r, std::max(d.g, d.b)) / full_scale);
  }
  return out;
}

}  // namespace sss
