#include "host/render/output_points.h"

#include "hls/kernels/fresnel.h"
#include "host/physics/dipole.h"

#include <algorithm>
#include <limits>
#include <stdexcept>

namespace sss {
namespace {

// Corners farther than this (scene units) from a pixel, or facing away from it, do not count.
double corner_reach(const Scene& scene) {
  double mean_free_path_mm = std::numeric_limits<double>::max();
  for (const DipoleChannel& c : dipole_channels(scene.material)) mean_free_path_mm = std::min(mean_free_path_mm, c.z_r);
  return mean_free_path_mm / scene.mm_per_unit;
}
constexpr float kMinimumFacing = 0.5f;  // cos of the largest angle between the pixel's and a corner's normal
constexpr float kMinimumTransmittance = 0.05f;  // of the largest: a corner seen more grazing does not count

}  // namespace

OutputPoints choose_output_points(const PreparedFrame& frame) {
  const int stride = frame.scene.algorithm.output_stride;
  const int width = frame.scene.camera.width, height = frame.scene.camera.height;
  OutputPoints points;
  points.stride = stride;
  points.weights.resize(frame.pixels.size());
  const float one_minus_f0 = static_cast<float>(1.0 - hls::schlick_f0(frame.scene.material.eta));
  for (const PixelHit& hit : frame.pixels)
    points.transmittance.push_back(hls::schlick_transmittance(glm::dot(hit.normal, hit.view), one_minus_f0, hls::Format{}));
  std::vector<int> visible(static_cast<std::size_t>(width) * height, -1);  // image pixel -> index into frame.pixels
  for (std::size_t p = 0; p < frame.pixels.size(); ++p) visible[frame.pixels[p].pixel] = static_cast<int>(p);
  auto on_grid = [&](int x, int y) { return x % stride == 0 && y % stride == 0; };
  std::vector<int> evaluated_slot(frame.pixels.size(), -1);
  auto evaluate = [&](std::size_t p) {
    if (evaluated_slot[p] < 0) evaluated_slot[p] = 0, points.evaluated.push_back(p);
  };
  for (std::size_t p = 0; p < frame.pixels.size(); ++p) {
    const uint32_t pixel = frame.pixels[p].pixel;
    if (on_grid(static_cast<int>(pixel % width), static_cast<int>(pixel / width))) evaluate(p);
  }
  const double reach = corner_reach(frame.scene);
  // Each pixel's corners, or the pixel itself when none of them counts.
  std::vector<std::array<std::pair<std::size_t, float>, 4>> corners(frame.pixels.size());
  std::vector<int> corner_count(frame.pixels.size(), 0);
  for (std::size_t p = 0; p < frame.pixels.size(); ++p) {
    const PixelHit& hit = frame.pixels[p];
    const int x = static_cast<int>(hit.pixel % width), y = static_cast<int>(hit.pixel / width);
    const int x0 = x - x % stride, y0 = y - y % stride;
    const float tx = static_cast<float>(x - x0) / stride, ty = static_cast<float>(y - y0) / stride;
    float total = 0.0f;
    for (int corner = 0; corner < 4; ++corner) {
      const int cx = x0 + (corner & 1) * stride, cy = y0 + (corner >> 1) * stride;
      if (cx >= width || cy >= height) continue;
      const int c = visible[static_cast<std::size_t>(cy) * width + cx];
      if (c < 0) continue;
      const PixelHit& other = frame.pixels[static_cast<std::size_t>(c)];
      if (glm::length(glm::dvec3(other.position) - glm::dvec3(hit.position)) > reach) continue;
      if (glm::dot(other.normal, hit.normal) < kMinimumFacing) continue;
      if (points.transmittance[static_cast<std::size_t>(c)] < kMinimumTransmittance * one_minus_f0) continue;
      const float w = ((corner & 1) ? tx : 1.0f - tx) * ((corner >> 1) ? ty : 1.0f - ty);
      if (w <= 0.0f) continue;
      corners[p][static_cast<std::size_t>(corner_count[p]++)] = {static_cast<std::size_t>(c), w};
      total += w;
    }
    if (total <= 1e-6f) {
      evaluate(p);
      corners[p][0] = {p, 1.0f};
      corner_count[p] = 1;
    } else {
      for (int k = 0; k < corner_count[p]; ++k) corners[p][static_cast<std::size_t>(k)].second /= total;
    }
  }
  std::sort(points.evaluated.begin(), points.evaluated.end());  // pixel order, as the host streams them
  for (std::size_t k = 0; k < points.evaluated.size(); ++k) evaluated_slot[points.evaluated[k]] = static_cast<int>(k);
  for (std::size_t p = 0; p < frame.pixels.size(); ++p)
    for (int k = 0; k < 4; ++k)
      points.weights[p][static_cast<std::size_t>(k)] =
          k < corner_count[p] ? std::pair<int, float>{evaluated_slot[corners[p][static_cast<std::size_t>(k)].first],
                                                      corners[p][static_cast<std::size_t>(k)].second}
                              : std::pair<int, float>{-1, 0.0f};
  return points;
}

std::vector<glm::vec3> interpolate_output(const OutputPoints& points, const std::vector<glm::vec3>& evaluated_values) {
  if (evaluated_values.size() != points.evaluated.size())
    throw std::logic_error("interpolate_output: " + std::to_string(evaluated_values.size()) + " values for " +
                           std::to_string(points.evaluated.size()) + " evaluated points");
  std::vector<glm::vec3> out(points.weights.size(), glm::vec3(0.0f));
  for (std::size_t p = 0; p < points.weights.size(); ++p) {
    const auto& own = points.weights[p];
    if (own[0].first >= 0 && own[0].second == 1.0f && points.evaluated[static_cast<std::size_t>(own[0].first)] == p) {
      out[p] = evaluated_values[static_cast<std::size_t>(own[0].first)];  // evaluated itself: exactly its value
      continue;
    }
    glm::vec3 b(0.0f);  // B times a constant, from the corners
    for (const auto& [index, weight] : own)
      if (index >= 0)
        b += weight * evaluated_values[static_cast<std::size_t>(index)] /
             points.transmittance[points.evaluated[static_cast<std::size_t>(index)]];
    out[p] = points.transmittance[p] * b;
  }
  return out;
}

}  // namespace sss
