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
// Taps per side of the window's centre: past it the window is subsampled evenly, each tap
// standing for its block of pixels (sum_over_blocks), which leaves the bunny's error as it is
// with 12 (p99 6.11 % against 6.18 %, docs/accuracy.md) at a ninth of the taps.
constexpr int kMaxTapsPerSide = 6;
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
      for (int c = 0; c < 3; ++c) bins_[i][c] = static_cast<float>(dipole_rd(channels[c], r) * std::exp(-0.5 * t));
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

// One pixel of the image as a tap of the window: its position, and (E A, A), or their sums over
// the block around it (sum_over_blocks); A = 0 where no surface was hit.
struct ScreenTap {
  glm::vec3 position{0.0f};
  glm::vec4 sums{0.0f};
};

// Replaces each pixel's (E A, A) by their sums over the block of odd side s centred on it:
// sliding sums along the rows and then down the columns (in double, so that nothing drifts).
void sum_over_blocks(std::vector<ScreenTap>& image, int width, int height, int s) {
  const int half = s / 2;
  auto at = [&](int x, int y) { return static_cast<std::size_t>(y) * width + x; };
  std::vector<glm::vec4> rows(image.size());
  parallel_for(static_cast<std::size_t>(height), 16, [&](std::size_t begin, std::size_t end) {
    for (int y = static_cast<int>(begin); y < static_cast<int>(end); ++y) {
      glm::dvec4 sum(0.0);
      for (int k = 0; k < std::min(width, half); ++k) sum += glm::dvec4(image[at(k, y)].sums);
      for (int x = 0; x < width; ++x) {
        if (x + half < width) sum += glm::dvec4(image[at(x + half, y)].sums);
        rows[at(x, y)] = glm::vec4(sum);
        if (x - half >= 0) sum -= glm::dvec4(image[at(x - half, y)].sums);
      }
    }
  });
  std::vector<glm::dvec4> sums(static_cast<std::size_t>(width), glm::dvec4(0.0));
  for (int k = 0; k < std::min(height, half); ++k)
    for (int x = 0; x < width; ++x) sums[x] += glm::dvec4(rows[at(x, k)]);
  for (int y = 0; y < height; ++y)
    for (int x = 0; x < width; ++x) {
      if (y + half < height) sums[x] += glm::dvec4(rows[at(x, y + half)]);
      image[at(x, y)].sums = glm::vec4(sums[x]);
      if (y - half >= 0) sums[x] -= glm::dvec4(rows[at(x, y - half)]);
    }
}

}  // namespace

std::vector<glm::vec3> near_field_radiance(const std::vector<PixelHit>& pixels,
                                           const std::vector<glm::vec3>& transmitted_irradiance, const Scene& scene,
                                           double near_radius_mm, const std::array<double, 3>& near_reflectance) {
  const Camera& camera = scene.camera;
  const int width = camera.width, height = camera.height;
  const float f0 = normal_incidence_reflectance(scene.material.eta);
  const glm::vec3 reflectance(static_cast<float>(near_reflectance[0]), static_cast<float>(near_reflectance[1]),
                              static_cast<float>(near_reflectance[2]));
  const NearKernel kernel(scene.material, near_radius_mm);
  const float radius = static_cast<float>(near_radius_mm / scene.mm_per_unit);  // in scene units
  const float inv_radius2 = 1.0f / (radius * radius);
  const float reach2 = static_cast<float>(kReachInRadii * kReachInRadii);
  // A pixel's side at distance d from the eye is d * this (scene units).
  const float pixel_per_distance = 2.0f * std::tan(0.5f * glm::radians(camera.fov_y_degrees)) / static_cast<float>(height);

  // The image's pixels: position, and (E A, A) with A the surface area the pixel covers, its
  // distance from the eye squared over the cosine of its view angle (bounded at grazing angles).
  const std::size_t count = static_cast<std::size_t>(width) * height;
  std::vector<ScreenTap> image(count);
  std::vector<int> reach(pixels.size());
  int widest = 1;
  for (std::size_t p = 0; p < pixels.size(); ++p) {
    const PixelHit& hit = pixels[p];
    const glm::vec3 d = hit.position - camera.eye;
    const float area = glm::dot(d, d) / std::max(glm::dot(hit.normal, hit.view), 0.1f);
    image[hit.pixel] = {hit.position, glm::vec4(transmitted_irradiance[p] * area, area)};
    reach[p] = static_cast<int>(std::ceil(static_cast<float>(kReachInRadii) * radius / (std::sqrt(glm::dot(d, d)) * pixel_per_distance)));
    widest = std::max(widest, reach[p]);
  }
  // One step for the frame, odd so that each tap's block is centred on it: a tap stands for the
  // s x s block of pixels around it, so that a subsampled window still covers the surface once
  // (point taps would place a shadow's edge to within s pixels).
  const int s = std::max(1, (widest + kMaxTapsPerSide - 1) / kMaxTapsPerSide) | 1;
  if (s > 1) sum_over_blocks(image, width, height, s);

  std::vector<glm::vec3> radiance(pixels.size(), glm::vec3(0.0f));
  parallel_for(pixels.size(), 256, [&](std::size_t begin, std::size_t end) {
    for (std::size_t p = begin; p < end; ++p) {
      const PixelHit& hit = pixels[p];
      const float cos_view = glm::dot(hit.normal, hit.view);
      if (!(cos_view > 0.0f)) continue;
      const int taps = reach[p] / s;
      const int x0 = static_cast<int>(hit.pixel % width), y0 = static_cast<int>(hit.pixel / width);
      const int x_lo = x0 - std::min(taps, x0 / s) * s, x_hi = x0 + std::min(taps, (width - 1 - x0) / s) * s;
      glm::vec3 weighted(0.0f), weights(0.0f);
      for (int y = y0 - std::min(taps, y0 / s) * s; y <= y0 + std::min(taps, (height - 1 - y0) / s) * s; y += s)
        for (int x = x_lo; x <= x_hi; x += s) {
          const ScreenTap& tap = image[static_cast<std::size_t>(y) * width + x];
          if (!(tap.sums.w > 0.0f)) continue;
          const glm::vec3 d = tap.position - hit.position;
          const float t = glm::dot(d, d) * inv_radius2;
          if (!(t < reach2)) continue;
          const glm::vec3 k = kernel(t);
          weighted += k * glm::vec3(tap.sums);
          weights += k * tap.sums.w;
        }
      radiance[p] = (1.0f - schlick(f0, cos_view)) * std::numbers::inv_pi_v<float> * reflectance * weighted / weights;
    }
  });
  return radiance;
}

}  // namespace sss
