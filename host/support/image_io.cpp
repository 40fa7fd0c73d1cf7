#include "host/support/image_io.h"

#include <OpenImageIO/imageio.h>

#include <unistd.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <stdexcept>

namespace sss {
namespace {

// "dir/name.ext" -> "dir/name.partial<pid>.ext": OpenImageIO picks the format by the extension;
// the process id keeps two writers of the same file from sharing a temporary.
std::string partial_path(const std::string& path) {
  const std::filesystem::path p(path);
  return (p.parent_path() / (p.stem().string() + ".partial" + std::to_string(getpid()) + p.extension().string())).string();
}

void write_pixels(const std::string& path, int width, int height, OIIO::TypeDesc type, const void* data) {
  const std::string temporary = partial_path(path);
  auto out = OIIO::ImageOutput::create(temporary);
  if (!out) throw std::runtime_error(path + ": cannot create an image writer: " + OIIO::geterror());
  const OIIO::ImageSpec spec(width, height, 3, type);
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

glm::vec3 colour_ramp(float t) {
  static const std::array<glm::vec3, 6> stops = {glm::vec3(0, 0, 0), glm::vec3(0.1f, 0.2f, 0.9f), glm::vec3(0.1f, 0.8f, 0.3f),
                                                 glm::vec3(0.95f, 0.9f, 0.1f), glm::vec3(0.95f, 0.15f, 0.1f), glm::vec3(1, 1, 1)};
  // [0, 1] spans black to red; above 1 (beyond full scale) saturates towards white.
  const float x = std::clamp(t, 0.0f, 1.25f) * 4.0f;
  const int i = std::min(static_cast<int>(x), 4);
  return glm::mix(stops[i], stops[i + 1], x - i);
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
  if (!in) throw std::runtime_error(path + ": cannot open the image: " + OIIO::geterror());
  const OIIO::ImageSpec& spec = in->spec();
  if (spec.nchannels < 3) throw std::runtime_error(path + ": expected an RGB image");
  Image image(spec.width, spec.height);
  if (!in->read_image(0, 0, 0, 3, OIIO::TypeDesc::FLOAT, image.pixels.data()))
    throw std::runtime_error(path + ": cannot read the image: " + in->geterror());
  return image;
}

Image false_colour_difference(const Image& a, const Image& b, float full_scale) {
  if (a.width != b.width || a.height != b.height) throw std::runtime_error("difference of images of different sizes");
  Image out(a.width, a.height);
  for (std::size_t i = 0; i < a.pixels.size(); ++i) {
    const glm::vec3 d = glm::abs(a.pixels[i] - b.pixels[i]);
    out.pixels[i] = colour_ramp(std::max(d.r, std::max(d.g, d.b)) / full_scale);
  }
  return out;
}

}  // namespace sss
