#include "host/physics/near_field.h"

#include "host/physics/dipole.h"
#include "host/physics/fresnel.h"
#include "host/support/parallel.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <numbers>

namespace sss {

namespace {

// Beyond 3 R the kernel's weight w is below e^-4.5 and its tail is left out of both sums.
constexpr double kReachInRadii = 3.0;
// Taps per side of the screen window: past it the window is subsampled evenly, which the
// normalisation tolerates (1080p frames would otherwise take (2 * 20 + 1)^2 taps a pixel).
constexpr int kMaxTapsPerSide = 12;
constexpr int kKernelBins = 256;

// K(r) = Rd(r) w(r) per channel, tabulated in t = r^2 / R^2 over [0, kReachInRadii^2] and read
// with linear interpolation.
class NearKernel {
 public:
  NearKernel(const Material& material, double radius_mm) {
    const std::array<DipoleChannel, 3> channels = dipole_channels(material);
    for (int i = 0; i <= kKernelBins; ++i) {
      const double t = kReachInRadii * kReachInRadii * i / kKernelBins;
      const double r = std::sqrt(t) * radius_mm;
      for (int c = 0; c < 3; ++c)
        bins_[i][c] = static_cast<float>(dipole_rd(channels[c], r) * std::exp(-0.5 * t));
    }
  }
  // r2_over_radius2 < kReachInRadii^2
  glm::vec3 operator()(float r2_over_radius2) const {
    const float x = r2_over_radius2 * static_cast<float>(kKernelBins / (kReachInRadii * kReachInRadii));
    const int i = std::min(static_cast<int>(x), kKernelBins - 1);
    const float f = x - static_cast<float>(i);
    return bins_[i] * (1.0f - f) + bins_[i + 1] * f;
  }

 private:
  std::array<glm::vec3, kKernelBins + 1> bins_;
};

struct ScreenBlock {
  glm::vec3 irradiance{0.0f};  // the block's mean E, weighted by area
  float area = 0.0f;           // the surface area it covers (scene units, up to a constant)
};

// Per image pixel (x, y), the block of pixels [x - s/2, x - s/2 + s) x [y - s/2, y - s/2 + s),
// summed by rows and then by columns. A pixel's area is its distance from the eye squared over
// the cosine of its view angle (bounded at grazing angles).
std::vector<ScreenBlock> screen_blocks(const std::vector<PixelHit>& pixels, const std::vector<glm::vec3>& irradiance,
                                       const std::vector<int32_t>& index, const Camera& camera, int s) {
  const int width = camera.width, height = camera.height, half = s / 2;
  const std::size_t count = static_cast<std::size_t>(width) * height;
  std::vector<glm::vec4> own(count, glm::vec4(0.0f)), rows(count, glm::vec4(0.0f));
  for (std::size_t i = 0; i < count; ++i)
    if (index[i] >= 0) {
      const PixelHit& hit = pixels[index[i]];
      const glm::vec3 d = hit.position - camera.eye;
      const float area = glm::dot(d, d) / std::max(glm::dot(hit.normal, hit.view), 0.1f);
      own[i] = glm::vec4(irradiance[index[i]] * area, area);
    }
  for (int y = 0; y < height; ++y)
    for (int x = 0; x < width; ++x)
      for (int k = std::max(0, x - half); k < std::min(width, x - half + s); ++k)
        rows[static_cast<std::size_t>(y) * width + x] += own[static_cast<std::size_t>(y) * width + k];
  std::vector<ScreenBlock> blocks(count);
  for (int y = 0; y < height; ++y)
    for (int x = 0; x < width; ++x) {
      glm::vec4 sum(0.0f);
      for (int k = std::max(0, y - half); k < std::min(height, y - half + s); ++k) sum += rows[static_cast<std::size_t>(k) * width + x];
      ScreenBlock& b = blocks[static_cast<std::size_t>(y) * width + x];
      b.area = sum.w;
      if (sum.w > 0.0f) b.irradiance = glm::vec3(sum) / sum.w;
    }
  return blocks;
}

}  // namespace

std::vector<glm::vec3> near_field_radiance(const std::vector<PixelHit>& pixels,
                                           const std::vector<glm::vec3>& transmitted_irradiance, const Scene& scene,
                                           double near_radius_mm, const std::array<double, 3>& near_reflectance) {
  const Camera& camera = scene.camera;
  const float f0 = normal_incidence_reflectance(scene.material.eta);
  const glm::vec3 reflectance(static_cast<float>(near_reflectance[0]), static_cast<float>(near_reflectance[1]),
                              static_cast<float>(near_reflectance[2]));
  const NearKernel kernel(scene.material, near_radius_mm);
  const float radius = static_cast<float>(near_radius_mm / scene.mm_per_unit);  // in scene units
  const float inv_radius2 = 1.0f / (radius * radius);
  const float reach2 = static_cast<float>(kReachInRadii * kReachInRadii);
  // A pixel's side at distance d from the eye is d * this (scene units).
  const float pixel_per_distance =
      2.0f * std::tan(0.5f * glm::radians(camera.fov_y_degrees)) / static_cast<float>(camera.height);

  std::vector<int32_t> index(static_cast<std::size_t>(camera.width) * camera.height, -1);
  for (std::size_t p = 0; p < pixels.size(); ++p) index[pixels[p].pixel] = static_cast<int32_t>(p);
  // The window's step at each pixel: its reach in pixels over kMaxTapsPerSide.
  std::vector<int> reach(pixels.size()), step(pixels.size());
  for (std::size_t p = 0; p < pixels.size(); ++p) {
    const float pixel_side = glm::length(pixels[p].position - camera.eye) * pixel_per_distance;
    reach[p] = static_cast<int>(std::ceil(static_cast<float>(kReachInRadii) * radius / pixel_side));
    step[p] = std::max(1, (reach[p] + kMaxTapsPerSide - 1) / kMaxTapsPerSide);
  }
  // A tap of a window with step s stands for the s x s block of pixels it starts: its irradiance
  // is the block's area-weighted mean and its area the block's, so that a subsampled window still
  // covers the surface once (point taps would place a shadow's edge to within s pixels).
  std::vector<std::vector<ScreenBlock>> blocks(static_cast<std::size_t>(*std::max_element(step.begin(), step.end())) + 1);
  for (std::size_t p = 0; p < pixels.size(); ++p)
    if (blocks[step[p]].empty())
      blocks[step[p]] = screen_blocks(pixels, transmitted_irradiance, index, camera, step[p]);

  std::vector<glm::vec3> radiance(pixels.size(), glm::vec3(0.0f));
  parallel_for(pixels.size(), 256, [&](std::size_t begin, std::size_t end) {
    for (std::size_t p = begin; p < end; ++p) {
      const PixelHit& hit = pixels[p];
      const float cos_view = glm::dot(hit.normal, hit.view);
      if (!(cos_view > 0.0f)) continue;
      const int s = step[p];
      const std::vector<ScreenBlock>& block = blocks[s];
      const int x0 = static_cast<int>(hit.pixel % camera.width), y0 = static_cast<int>(hit.pixel / camera.width);
      glm::vec3 weighted(0.0f), weights(0.0f);
      for (int dy = -(reach[p] / s) * s; dy <= reach[p]; dy += s) {
        const int y = y0 + dy;
        if (y < 0 || y >= camera.height) continue;
        for (int dx = -(reach[p] / s) * s; dx <= reach[p]; dx += s) {
          const int x = x0 + dx;
          if (x < 0 || x >= camera.width) continue;
          const int32_t q = index[static_cast<std::size_t>(y) * camera.width + x];
          if (q < 0) continue;
          const glm::vec3 d = pixels[q].position - hit.position;
          const float t = glm::dot(d, d) * inv_radius2;
          if (!(t < reach2)) continue;
          const ScreenBlock& b = block[static_cast<std::size_t>(y) * camera.width + x];
          const glm::vec3 w = kernel(t) * b.area;
          weighted += w * b.irradiance;
          weights += w;
        }
      }
      radiance[p] = (1.0f - schlick(f0, cos_view)) * std::numbers::inv_pi_v<float> * reflectance * weighted / weights;
    }
  });
  return radiance;
}

}  // namespace sss
