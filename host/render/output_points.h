// Fewer output points (docs/realtime.md): pass 2 evaluates L_sss only at every `stride`-th pixel
// of every `stride`-th row, and the host interpolates the rest from the evaluated corners of its
// cell, as it composes the image (paper Fig. 5). What is interpolated is B (eq. 2), smooth over
// the mean free path: each corner's L_sss divided by its own Ft(cos phi), times the pixel's
// (eq. 1), as the view-dependent factor changes from pixel to pixel. The weights are bilinear
// and geometry-aware: a corner counts only if it lies within one mean free path of the pixel,
// faces the same way (so no value crosses a silhouette or a fold) and is not seen at a grazing
// angle (where Ft vanishes); a pixel with no such corner is evaluated itself.
// The SSS term varies over the mean free path, which at 512x512 spans many pixels, so the error
// is small and is measured against the converged reference.
#pragma once

#include "host/scene/frame.h"

#include <array>
#include <cstddef>
#include <utility>
#include <vector>

namespace sss {

struct OutputPoints {
  int stride = 1;
  std::vector<float> transmittance;   // Ft(cos phi) of every visible pixel
  std::vector<std::size_t> evaluated;  // indices into PreparedFrame::pixels, in pixel order
  // For every visible pixel: up to four (index into `evaluated`, weight), the weights summing to 1
  // (index -1: unused).
  std::vector<std::array<std::pair<int, float>, 4>> weights;
};

// The points to evaluate for `frame` at the scene's output_stride (every visible pixel at 1).
OutputPoints choose_output_points(const PreparedFrame& frame);

// Every visible pixel's L_sss from the L_sss at the evaluated points.
std::vector<glm::vec3> interpolate_output(const OutputPoints& points, const std::vector<glm::vec3>& evaluated_values);

}  // namespace sss
