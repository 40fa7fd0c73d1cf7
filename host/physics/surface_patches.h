// The converged reference's own discretisation of the lit surface, independent of the STL and of
// the mesh's vertex density: every triangle is cut into patches no longer than a target edge, the
// irradiance E of eq. (3) is evaluated inside each patch (with occlusion rays of its own) and
// modelled as linear over it, and patches where that model misses E (shadow edges, the
// terminator) are cut further.
#pragma once

#include "host/scene/mesh.h"
#include "host/scene/ray_scene.h"
#include "host/scene/scene.h"

#include <glm/glm.hpp>

#include <array>
#include <vector>

namespace sss {

// A triangle of the surface with E linear over it: E(x) = sum_k b_k(x) corner_irradiance[k],
// b the barycentric coordinates of x.
struct SurfacePatch {
  std::array<glm::dvec3, 3> corners;            // scene units
  std::array<glm::dvec3, 3> corner_irradiance;  // per channel, >= 0 (per mm^2)
  double area_mm2 = 0.0;
  // |E(centroid) - model(centroid)| * area: how far the linear model may be off, as a flux.
  glm::dvec3 flux_error{0.0};

  // Integral of E over the patch: area times the mean of the corner values.
  glm::dvec3 flux() const {
    return area_mm2 * (corner_irradiance[0] + corner_irradiance[1] + corner_irradiance[2]) / 3.0;
  }
};

struct PatchSettings {
  double edge_mm = 1.0;             // longest edge of the first cut
  int max_depth = 3;                // further halvings where the linear model misses E
  double refine_fraction = 0.02;    // ... by more than this fraction of the local E (per channel)
};

struct PatchStats {
  std::size_t base_patches = 0, patches = 0, irradiance_points = 0;
  double edge_mm = 0.0;
  glm::dvec3 max_irradiance{0.0};
};

// Eq. (3) at one surface point for one light, without occlusion: L * Ft(cos) * cos (* 1/d^2).
glm::dvec3 unoccluded_irradiance(const Scene& scene, const Light& light, glm::dvec3 position, glm::dvec3 normal);

std::vector<SurfacePatch> surface_patches(const Scene& scene, const Mesh& mesh, const RayScene& rays,
                                          const PatchSettings& settings, PatchStats* stats = nullptr);

}  // namespace sss
