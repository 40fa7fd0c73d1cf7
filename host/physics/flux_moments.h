// The moments of the flux E dA over a part of the surface, about a centre: what the reference's
// expansion of eq. (2) needs (host/physics/reference.cpp). For one channel, with u = y - centre,
//   flux = integral E dA,  first = integral E u dA,  second = integral E u u^T dA,
// and radius bounds |u| over the part.
#pragma once

#include <glm/glm.hpp>

#include <array>

namespace sss {

struct FluxMoments {
  glm::dvec3 centre{0.0};  // mm
  double radius = 0.0;     // mm
  glm::dvec3 flux{0.0};    // per channel
  std::array<glm::dvec3, 3> first{};
  std::array<glm::dmat3, 3> second{};
};

// A flat triangle (corners in mm, area in mm^2) with E linear over it (corner values per channel),
// about its area centroid. Exact: integral of b_i b_j b_k over a triangle is 2A i! j! k! / (i+j+k+2)!
// for the barycentric coordinates b.
FluxMoments triangle_moments(const std::array<glm::dvec3, 3>& corners_mm,
                             const std::array<glm::dvec3, 3>& corner_irradiance, double area_mm2);

// The moments of the union of two parts, about the flux-weighted mean of their centres.
FluxMoments combine(const FluxMoments& a, const FluxMoments& b);

}  // namespace sss
