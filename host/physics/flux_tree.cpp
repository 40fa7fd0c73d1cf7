#include "host/physics/flux_tree.h"

#include <algorithm>
#include <limits>

namespace sss {
namespace {

constexpr uint32_t kLeafPatches = 4;

double farthest_corner(glm::dvec3 x, glm::dvec3 lo, glm::dvec3 hi) {
  return glm::length(glm::max(glm::abs(x - lo), glm::abs(x - hi)));
}

}  // namespace

FluxTree::FluxTree(const std::vector<SurfacePatch>& patches, double mm_per_unit) {
  for (const SurfacePatch& p : patches) {
    const glm::dvec3 f = p.flux();
    if (!(f.x > 0.0 || f.y > 0.0 || f.z > 0.0)) continue;
    FluxPatch q;
    for (int k = 0; k < 3; ++k) q.corners[k] = p.corners[k] * mm_per_unit;
    q.corner_irradiance = p.corner_irradiance;
    q.area_mm2 = p.area_mm2;
    q.flux_error = p.flux_error;
    q.moments = triangle_moments(q.corners, q.corner_irradiance, q.area_mm2);
    patches_.push_back(q);
  }
  if (patches_.empty()) return;
  nodes_.reserve(2 * patches_.size() / kLeafPatches + 2);
  build(0, static_cast<uint32_t>(patches_.size()));
}

uint32_t FluxTree::build(uint32_t first, uint32_t count) {
  FluxNode node;
  node.lo = glm::dvec3(std::numeric_limits<double>::max());
  node.hi = -node.lo;
  glm::dvec3 centre_lo = node.lo, centre_hi = node.hi;
  for (uint32_t i = first; i < first + count; ++i) {
    const FluxPatch& p = patches_[i];
    for (const glm::dvec3& c : p.corners) node.lo = glm::min(node.lo, c), node.hi = glm::max(node.hi, c);
    centre_lo = glm::min(centre_lo, p.moments.centre), centre_hi = glm::max(centre_hi, p.moments.centre);
    node.flux_error_squared += p.flux_error * p.flux_error;
  }
  const uint32_t index = static_cast<uint32_t>(nodes_.size());
  nodes_.push_back(node);
  if (count <= kLeafPatches) {
    FluxMoments m = patches_[first].moments;
    for (uint32_t i = first + 1; i < first + count; ++i) m = combine(m, patches_[i].moments);
    m.radius = std::min(m.radius, farthest_corner(m.centre, node.lo, node.hi));
    nodes_[index].moments = m;
    nodes_[index].first = first;
    nodes_[index].count = count;
    return index;
  }
  // Median split of the patch centres along their widest axis.
  const glm::dvec3 extent = centre_hi - centre_lo;
  const int axis = extent.x >= extent.y && extent.x >= extent.z ? 0 : extent.y >= extent.z ? 1 : 2;
  const uint32_t half = count / 2;
  std::nth_element(patches_.begin() + first, patches_.begin() + first + half, patches_.begin() + first + count,
                   [axis](const FluxPatch& a, const FluxPatch& b) { return a.moments.centre[axis] < b.moments.centre[axis]; });
  const uint32_t left = build(first, half);
  const uint32_t right = build(first + half, count - half);
  FluxMoments m = combine(nodes_[left].moments, nodes_[right].moments);
  m.radius = std::min(m.radius, farthest_corner(m.centre, node.lo, node.hi));
  nodes_[index].moments = m;
  nodes_[index].first = left;
  nodes_[index].second = right;
  return index;
}

}  // namespace sss
