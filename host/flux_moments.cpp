#include "host/flux_moments.h"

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
  // A/10 if all equal, A/30 if two are, A/60 if none.
  auto triple = [&](int k, int i, int j) {
    const int equal = (k == i) + (k == j) + (i == j);
    return area_mm2 * (equal == 3 ? 1.0 / 10.0 : equal == 1 ? 1.0 / 30.0 : 1.0 / 60.0);
  };
  for (int c = 0; c < 3; ++c) {
    for (int k = 0; k < 3; ++k) {
      const double e = corner_irradiance[k][c];
      m.flux[c] += e * area_mm2 / 3.0;
      for (int j = 0; j < 3; ++j) {
        m.first[c] += e * area_mm2 * (k == j ? 2.0 : 1.0) / 12.0 * u[j];
        for (int i = 0; i < 3; ++i) m.second[c] += e * triple(k, i, j) * glm::outerProduct(u[i], u[j]);
      }
    }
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
