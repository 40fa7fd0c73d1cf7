#include "host/physics/near_field.h"

#include "host/physics/dipole.h"
#include "host/physics/fresnel.h"
#include "host/support/parallel.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <numbers>

#include <xsimd/xsimd.hpp>

namespace sss {

namespace {

// Beyond 3 R the kernel's weight w is below e^-4.5 and its tail is left out of both sums.
constexpr double kReachInRadii = 3.0;
// Taps per side of the window's centre: past it the window is subsampled evenly, each tap
// standing for its block of pixels (sum_over_blocks), which leaves the bunny's error as it is
// with 12 (p99 6.11 % against 6.18 %, docs/accuracy.md) at a ninth of the taps.
constexpr int kMaxTapsPerSide = 6;
constexpr int kKernelBins = 1024;

// K(r) = Rd(r) w(r) per channel, tabulated in u = r / R over [0, kReachInRadii] (one array per
// channel, for the vector gathers) and read at the nearest bin, one gather a channel where
// interpolation took two: bins of R / 341, so that even a core of Rd much narrower than R (z_r
// of a tenth of R) spans tens of them.
class NearKernel {
 public:
  using Batch = xsimd::batch<float>;
  using Index = xsimd::batch<int32_t>;

  NearKernel(const Material& material, double radius_mm) {
    const std::array<DipoleChannel, 3> channels = dipole_channels(material);
    for (int i = 0; i < kKernelBins; ++i) {
      const double u = kReachInRadii * i / (kKernelBins - 1);
      for (int c = 0; c < 3; ++c) bins_[c][i] = static_cast<float>(dipole_rd(channels[c], u * radius_mm) * std::exp(-0.5 * u * u));
    }
  }
  // K on each lane's t = r^2 / R^2, zero where t >= kReachInRadii^2.
  std::array<Batch, 3> operator()(Batch t) const {
    const float reach2 = static_cast<float>(kReachInRadii * kReachInRadii);
    const auto inside = t < Batch(reach2);
    const Batch u = xsimd::sqrt(xsimd::min(t, Batch(reach2)));
    const Index i = xsimd::batch_cast<int32_t>(u * Batch(static_cast<float>((kKernelBins - 1) / kReachInRadii)) + Batch(0.5f));
    std::array<Batch, 3> k;
    for (int c = 0; c < 3; ++c) k[c] = xsimd::select(inside, Batch::gather(bins_[c].data(), i), Batch(0.0f));
    return k;
  }

 private:
  std::array<std::array<float, kKernelBins>, 3> bins_;
};

// The image as planes (structure of arrays), with a border of `pad` empty pixels on every side so
// that no tap of a window leaves it: each pixel's position (far away where no surface was hit, so
// that its kernel weight is zero), and (E A, A), or their sums over the block around it.
struct ScreenPlanes {
  int width, height, pad, stride;
  std::vector<float> x, y, z;
  std::array<std::vector<float>, 4> sums;  // E A per channel, A

  ScreenPlanes(int w, int h, int border) : width(w), height(h), pad(border), stride(w + 2 * border) {
    const std::size_t count = static_cast<std::size_t>(stride) * (h + 2 * border);
    for (std::vector<float>* plane : {&x, &y, &z}) plane->assign(count, std::numeric_limits<float>::max());
    for (std::vector<float>& plane : sums) plane.assign(count, 0.0f);
  }
  std::size_t at(int px, int py) const { return static_cast<std::size_t>(py + pad) * stride + (px + pad); }
};

// Replaces each pixel's sums by their sums over the block of odd side s centred on it: sliding
// sums along the rows and then down the columns (in double, so that nothing drifts); the border
// is at least s / 2 wide and empty, so the windows need no bounds.
void sum_over_blocks(ScreenPlanes& image, int s) {
  const int half = s / 2, rows = image.height + 2 * image.pad;
  std::vector<float> along(image.sums[0].size(), 0.0f);
  for (std::vector<float>& plane : image.sums) {
    parallel_for(static_cast<std::size_t>(rows), 16, [&](std::size_t begin, std::size_t end) {
      for (std::size_t row = begin; row < end; ++row) {
        const float* in = plane.data() + row * image.stride;
        float* out = along.data() + row * image.stride;
        double sum = 0.0;
        for (int k = 0; k < s - 1; ++k) sum += in[k];
        for (int x = half; x + half < image.stride; ++x) {
          sum += in[x + half];
          out[x] = static_cast<float>(sum);
          sum -= in[x - half];
        }
      }
    });
    std::vector<double> sum(static_cast<std::size_t>(image.stride), 0.0);
    for (int k = 0; k < s - 1; ++k)
      for (int x = 0; x < image.stride; ++x) sum[x] += along[static_cast<std::size_t>(k) * image.stride + x];
    for (int row = half; row + half < rows; ++row) {
      const float* enter = along.data() + static_cast<std::size_t>(row + half) * image.stride;
      const float* leave = along.data() + static_cast<std::size_t>(row - half) * image.stride;
      float* out = plane.data() + static_cast<std::size_t>(row) * image.stride;
      for (int x = 0; x < image.stride; ++x) {
        sum[x] += enter[x];
        out[x] = static_cast<float>(sum[x]);
        sum[x] -= leave[x];
      }
    }
  }
}

}  // namespace

std::vector<glm::vec3> near_field_radiance(const std::vector<PixelHit>& pixels,
                                           const std::vector<glm::vec3>& transmitted_irradiance, const Scene& scene,
                                           double near_radius_mm, const std::array<double, 3>& near_reflectance) {
  using Batch = NearKernel::Batch;
  constexpr int kLanes = static_cast<int>(Batch::size);
  const Camera& camera = scene.camera;
  const int width = camera.width, height = camera.height;
  const float f0 = normal_incidence_reflectance(scene.material.eta);
  const glm::vec3 reflectance(static_cast<float>(near_reflectance[0]), static_cast<float>(near_reflectance[1]),
                              static_cast<float>(near_reflectance[2]));
  const NearKernel kernel(scene.material, near_radius_mm);
  const float radius = static_cast<float>(near_radius_mm / scene.mm_per_unit);  // in scene units
  const float inv_radius2 = 1.0f / (radius * radius);
  // A pixel's side at distance d from the eye is d * this (scene units).
  const float pixel_per_distance = 2.0f * std::tan(0.5f * glm::radians(camera.fov_y_degrees)) / static_cast<float>(height);

  // A pixel's reach in pixels: kReachInRadii R at its distance from the eye.
  const float reach_times_distance = static_cast<float>(kReachInRadii) * radius / pixel_per_distance;
  std::vector<int32_t> index(static_cast<std::size_t>(width) * height, -1);
  int widest = 1;
  for (std::size_t p = 0; p < pixels.size(); ++p) {
    index[pixels[p].pixel] = static_cast<int32_t>(p);
    widest = std::max(widest, static_cast<int>(std::ceil(reach_times_distance / glm::length(pixels[p].position - camera.eye))));
  }
  // One step for the frame, odd so that each tap's block is centred on it: a tap stands for the
  // s x s block of pixels around it, so that a subsampled window still covers the surface once
  // (point taps would place a shadow's edge to within s pixels).
  const int s = std::max(1, (widest + kMaxTapsPerSide - 1) / kMaxTapsPerSide) | 1;
  // A pixel's A is the surface area it covers: its distance from the eye squared over the cosine
  // of its view angle (bounded at grazing angles).
  ScreenPlanes image(width, height, widest + s + kLanes);
  for (std::size_t p = 0; p < pixels.size(); ++p) {
    const PixelHit& hit = pixels[p];
    const glm::vec3 d = hit.position - camera.eye;
    const float area = glm::dot(d, d) / std::max(glm::dot(hit.normal, hit.view), 0.1f);
    const std::size_t q = image.at(static_cast<int>(hit.pixel % width), static_cast<int>(hit.pixel / width));
    image.x[q] = hit.position.x, image.y[q] = hit.position.y, image.z[q] = hit.position.z;
    for (int c = 0; c < 3; ++c) image.sums[c][q] = transmitted_irradiance[p][c] * area;
    image.sums[3][q] = area;
  }
  if (s > 1) sum_over_blocks(image, s);

  // kLanes neighbouring pixels of a row at a time: their taps at the same offset are neighbours
  // in the planes too, so every tap is a vector load and only the kernel's table is gathered.
  std::vector<glm::vec3> radiance(pixels.size(), glm::vec3(0.0f));
  parallel_for(static_cast<std::size_t>(height), 4, [&](std::size_t begin, std::size_t end) {
    for (int y0 = static_cast<int>(begin); y0 < static_cast<int>(end); ++y0)
      for (int x0 = 0; x0 < width; x0 += kLanes) {
        const std::size_t centre = image.at(x0, y0);
        const Batch cx = Batch::load_unaligned(image.x.data() + centre), cy = Batch::load_unaligned(image.y.data() + centre),
                    cz = Batch::load_unaligned(image.z.data() + centre);
        // The group's widest reach (0 where no lane hit a surface: its distance is infinite).
        const Batch ex = cx - Batch(camera.eye.x), ey = cy - Batch(camera.eye.y), ez = cz - Batch(camera.eye.z);
        std::array<float, kLanes> lane_reach;
        xsimd::ceil(Batch(reach_times_distance) / xsimd::sqrt(ex * ex + ey * ey + ez * ez)).store_unaligned(lane_reach.data());
        const float group_reach = *std::max_element(lane_reach.begin(), lane_reach.end());
        if (!(group_reach > 0.0f)) continue;
        const int taps = static_cast<int>(group_reach) / s;
        std::array<Batch, 3> weighted{Batch(0.0f), Batch(0.0f), Batch(0.0f)}, weights = weighted;
        for (int ky = -taps; ky <= taps; ++ky)
          for (int kx = -taps; kx <= taps; ++kx) {
            const std::size_t q = image.at(x0 + kx * s, y0 + ky * s);
            const Batch dx = Batch::load_unaligned(image.x.data() + q) - cx, dy = Batch::load_unaligned(image.y.data() + q) - cy,
                        dz = Batch::load_unaligned(image.z.data() + q) - cz;
            const std::array<Batch, 3> k = kernel((dx * dx + dy * dy + dz * dz) * Batch(inv_radius2));
            const Batch area = Batch::load_unaligned(image.sums[3].data() + q);
            for (int c = 0; c < 3; ++c) {
              weighted[c] += k[c] * Batch::load_unaligned(image.sums[c].data() + q);
              weights[c] += k[c] * area;
            }
          }
        std::array<std::array<float, kLanes>, 3> num, den;
        for (int c = 0; c < 3; ++c) weighted[c].store_unaligned(num[c].data()), weights[c].store_unaligned(den[c].data());
        for (int j = 0; j < kLanes && x0 + j < width; ++j) {
          const int32_t p = index[static_cast<std::size_t>(y0) * width + x0 + j];
          if (p < 0) continue;
          const float cos_view = glm::dot(pixels[p].normal, pixels[p].view);
          if (!(cos_view > 0.0f)) continue;
          const glm::vec3 mean(num[0][j] / den[0][j], num[1][j] / den[1][j], num[2][j] / den[2][j]);
          radiance[p] = (1.0f - schlick(f0, cos_view)) * std::numbers::inv_pi_v<float> * reflectance * mean;
        }
      }
  });
  return radiance;
}

}  // namespace sss
