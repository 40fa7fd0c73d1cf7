#include "host/physics/flux_moments.h"

#include <algorithm>

namespace sss {

FluxMoments triangle_moments(const std::array<glm::dvec3, 3>& corners_mm,
                             const std::array<glm::dvec3, 3>& corner_irradiance, double area_mm2) {
  FluxMoments m;
  m.centre = (corners_mm[0] + corners_mm[1] + corners_mm[2]) / 3.0;
  std::array<glm::dvec3, 3> u;
  for (int k = 0; k < 3; ++k) {
    u[k] = corners_mm[k] - m.centre;
    m.radius = std::max(m.radius, glm::length(u[k]));
  }
  // E = sum_k b_k E_k and y - centre = sum_j b_j u_j, so each moment is a sum of integrals of
  // products of barycentric coordinates: of b_k, A/3; of b_k b_j, A (1 + [k=j]) / 12; of b_k b_i b_j,
  // A/60 (1 + [i=j] + [k=i] + [k=j] + 2 [k=i=j]). With sum_j u_j = 0 about the centroid these give
  //   first = A/12 sum_k E_k u_k,  second = A/60 (sum_k E_k S + 2 sum_k E_k u_k u_k^T),
  // S = sum_j u_j u_j^T.
  glm::dmat3 spread(0.0);
  for (int k = 0; k < 3; ++k) spread += glm::outerProduct(u[k], u[k]);
  for (int c = 0; c < 3; ++c) {
    const double e0 = corner_irradiance[0][c], e1 = corner_irradiance[1][c], e2 = corner_irradiance[2][c];
    m.flux[c] = area_mm2 * (e0 + e1 + e2) / 3.0;
    m.first[c] = area_mm2 / 12.0 * (e0 * u[0] + e1 * u[1] + e2 * u[2]);
    m.second[c] = area_mm2 / 60.0 *
                  ((e0 + e1 + e2) * spread + 2.0 * (e0 * glm::outerProduct(u[0], u[0]) + e1 * glm::outerProduct(u[1], u[1]) +
                                                   e2 * glm::outerProduct(u[2], u[2])));
  }
  return m;
}

FluxMoments combine(const FluxMoments& a, const FluxMoments& b) {
  const double wa = a.flux.x + a.flux.y + a.flux.z, wb = b.flux.x + b.flux.y + b.flux.z;
  FluxMoments m;
  m.centre = wa + wb > 0.0 ? (wa * a.centre + wb * b.centre) / (wa + wb) : 0.5 * (a.centre + b.centre);
  for (const FluxMoments* part : {&a, &b}) {
    const glm::dvec3 shift = part->centre - m.centre;  // u about the new centre = u about the old + shift
    m.radius = std::max(m.radius, part->radius + glm::length(shift));
    for (int c = 0; c < 3; ++c) {
      m.flux[c] += part->flux[c];
      m.first[c] += part->first[c] + part->flux[c] * shift;
      m.second[c] += part->second[c] + glm::outerProduct(part->first[c], shift) + glm::outerProduct(shift, part->first[c]) +
                     part->flux[c] * glm::outerProduct(shift, shift);
    }
  }
  return m;
}

}  // namespace sss
