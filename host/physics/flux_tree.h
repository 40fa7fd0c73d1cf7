// A bounding-volume hierarchy over the reference's surface patches, each node holding the moments
// of the flux E dA below it: the hierarchical evaluation of eq. (2) of Jensen and Buhler 2002,
// with a truncated expansion and a bound of its remainder instead of a heuristic criterion
// (host/physics/reference.cpp). Everything in mm.
#pragma once

#include "host/physics/flux_moments.h"
#include "host/physics/surface_patches.h"

#include <cstdint>
#include <vector>

namespace sss {

struct FluxNode {
  glm::dvec3 lo{0.0}, hi{0.0};  // bounding box of its patches
  FluxMoments moments;
  glm::dvec3 flux_error_squared{0.0};  // sum of its patches' flux_error^2
  uint32_t first = 0;           // leaf: first patch; inner: left child
  uint32_t second = 0;          // inner: right child
  uint32_t count = 0;           // leaf: number of patches; inner: 0
};

// A patch in mm with its moments.
struct FluxPatch {
  std::array<glm::dvec3, 3> corners;  // mm
  std::array<glm::dvec3, 3> corner_irradiance;
  double area_mm2 = 0.0;
  glm::dvec3 flux_error{0.0};
  FluxMoments moments;
};

class FluxTree {
 public:
  // Patches without flux are dropped (they add nothing to eq. (2)); the rest are reordered so
  // that every leaf's are contiguous.
  FluxTree(const std::vector<SurfacePatch>& patches, double mm_per_unit);

  const std::vector<FluxNode>& nodes() const { return nodes_; }  // nodes()[0] is the root (if any)
  const std::vector<FluxPatch>& patches() const { return patches_; }

 private:
  uint32_t build(uint32_t first, uint32_t count);
  std::vector<FluxPatch> patches_;
  std::vector<FluxNode> nodes_;
};

}  // namespace sss
