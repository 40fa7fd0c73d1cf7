#include "host/physics/surface_patches.h"

#include "host/support/parallel.h"
#include "host/physics/reference.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace sss {

glm::dvec3 unoccluded_irradiance(const Scene& scene, const Light& light, glm::dvec3 position, glm::dvec3 normal) {
  glm::dvec3 towards = -glm::dvec3(light.direction);
  double falloff = 1.0;
  if (light.type == Light::Type::Point) {
    const glm::dvec3 d = glm::dvec3(light.position) - position;
    const double d2 = glm::dot(d, d);
    if (!(d2 > 0.0)) return glm::dvec3(0.0);
    towards = d / std::sqrt(d2);
    falloff = 1.0 / (d2 * scene.mm_per_unit * scene.mm_per_unit);  // intensity / distance^2, distance in mm
  }
  const double cos_theta = glm::dot(normal, towards);
  if (!(cos_theta > 0.0)) return glm::dvec3(0.0);
  return glm::dvec3(light.intensity) * (reference_fresnel_transmittance(scene.material.eta, cos_theta) * cos_theta * falloff);
}

namespace {

using Barycentric = std::array<glm::dvec3, 3>;  // a patch's corners in its mesh triangle's coordinates

// The triangle of the mesh a patch lies in, and how E is evaluated on it.
struct TriangleContext {
  const Scene& scene;
  const RayScene& rays;
  std::array<glm::dvec3, 3> vertices;
  std::array<glm::dvec3, 3> normals;
  glm::dvec3 geometric_normal;  // unit
  double mm2_per_barycentric_area;  // patch area in mm^2 per unit of barycentric area

  glm::dvec3 position(glm::dvec3 b) const { return b.x * vertices[0] + b.y * vertices[1] + b.z * vertices[2]; }

  // Eq. (3) at a point of the triangle: the interpolated shading normal (as the primary rays use),
  // every light that it faces and that an occlusion ray reaches.
  glm::dvec3 irradiance(glm::dvec3 b) const {
    const glm::dvec3 x = position(b);
    glm::dvec3 normal = b.x * normals[0] + b.y * normals[1] + b.z * normals[2];
    normal = glm::length(normal) > 0.0 ? glm::normalize(normal) : geometric_normal;
    // The ray leaves on the side the shading normal points to.
    const glm::dvec3 offset_normal = glm::dot(geometric_normal, normal) >= 0.0 ? geometric_normal : -geometric_normal;
    // Rays from the flat face near a terminator would be shadowed by the neighbouring faces: noise
    // in E that no resolution removes.
    const glm::vec3 origin(smooth_surface_point(vertices, normals, b));
    glm::dvec3 e(0.0);
    for (const Light& light : scene.lights) {
      const glm::dvec3 lit = unoccluded_irradiance(scene, light, x, normal);
      if (lit == glm::dvec3(0.0)) continue;
      if (rays.light_visible(origin, glm::vec3(offset_normal), light)) e += lit;
    }
    return e;
  }
};

// The linear model of E over a patch from E at its three interior points q_k (barycentric 2/3 at
// corner k, 1/6 at the others, the degree-2 exact rule): a linear function with corner values v
// has q_k = v_k / 2 + (v_0 + v_1 + v_2) / 6, so v_k = 2 q_k - (q_0 + q_1 + q_2) / 3. Where the model
// would go negative at a corner (E is never negative: near a terminator or a shadow edge) the
// corners are clamped at zero and rescaled to the same mean, so the flux stays the rule's.
std::array<glm::dvec3, 3> linear_model(const std::array<glm::dvec3, 3>& q) {
  const glm::dvec3 mean = (q[0] + q[1] + q[2]) / 3.0;
  std::array<glm::dvec3, 3> v;
  for (int k = 0; k < 3; ++k) v[k] = 2.0 * q[k] - mean;
  for (int c = 0; c < 3; ++c) {
    if (v[0][c] >= 0.0 && v[1][c] >= 0.0 && v[2][c] >= 0.0) continue;
    double clamped_mean = 0.0;
    for (int k = 0; k < 3; ++k) clamped_mean += std::max(v[k][c], 0.0) / 3.0;
    for (int k = 0; k < 3; ++k) v[k][c] = clamped_mean > 0.0 ? std::max(v[k][c], 0.0) * mean[c] / clamped_mean : mean[c];
  }
  return v;
}

double barycentric_area(const Barycentric& b) {
  // The fraction of the mesh triangle's area: |det| of the corners' (b.y, b.z) coordinates (the
  // whole triangle, (0,0) (1,0) (0,1), has |det| = 1).
  return std::abs((b[1].y - b[0].y) * (b[2].z - b[0].z) - (b[2].y - b[0].y) * (b[1].z - b[0].z));
}

void refine(const TriangleContext& t, const Barycentric& b, int depth, const PatchSettings& settings,
            const glm::dvec3& largest_irradiance, std::vector<SurfacePatch>& out, std::size_t& points) {
  const glm::dvec3 centroid = (b[0] + b[1] + b[2]) / 3.0;
  std::array<glm::dvec3, 3> q;
  for (int k = 0; k < 3; ++k) q[k] = t.irradiance((4.0 * b[k] + b[(k + 1) % 3] + b[(k + 2) % 3]) / 6.0);
  const glm::dvec3 at_centroid = t.irradiance(centroid);
  points += 4;
  // Refined where the model misses E by more than a fraction of the local irradiance, or of a
  // hundredth of the largest where the patch is dark: near a terminator E is small but its kink
  // is all of it.
  const glm::dvec3 mean = (q[0] + q[1] + q[2]) / 3.0;
  const glm::dvec3 miss = glm::abs(at_centroid - mean);
  const glm::dvec3 allowed = settings.refine_fraction * glm::max(glm::max(mean, at_centroid), 0.01 * largest_irradiance);
  if (depth < settings.max_depth && (miss.x > allowed.x || miss.y > allowed.y || miss.z > allowed.z)) {
    const glm::dvec3 m01 = 0.5 * (b[0] + b[1]), m12 = 0.5 * (b[1] + b[2]), m20 = 0.5 * (b[2] + b[0]);
    for (const Barycentric& child : {Barycentric{b[0], m01, m20}, Barycentric{m01, b[1], m12},
                                     Barycentric{m20, m12, b[2]}, Barycentric{m12, m20, m01}})
      refine(t, child, depth + 1, settings, largest_irradiance, out, points);
    return;
  }
  SurfacePatch patch;
  for (int k = 0; k < 3; ++k) patch.corners[k] = t.position(b[k]);
  patch.corner_irradiance = linear_model(q);
  patch.area_mm2 = barycentric_area(b) * t.mm2_per_barycentric_area;
  patch.flux_error = miss * patch.area_mm2;
  out.push_back(patch);
}

// An upper bound of E per channel over the surface, for the refinement threshold: every
// directional light at normal incidence, every point light at its nearest vertex.
glm::dvec3 irradiance_bound(const Scene& scene, const Mesh& mesh) {
  glm::dvec3 bound(0.0);
  for (const Light& light : scene.lights) {
    double falloff = 1.0;
    if (light.type == Light::Type::Point) {
      double nearest = std::numeric_limits<double>::max();
      for (glm::vec3 p : mesh.positions) nearest = std::min(nearest, glm::length(glm::dvec3(light.position) - glm::dvec3(p)));
      const double nearest_mm = std::max(nearest * scene.mm_per_unit, 1e-9);
      falloff = 1.0 / (nearest_mm * nearest_mm);
    }
    bound += glm::dvec3(light.intensity) * falloff;
  }
  return bound;
}

}  // namespace

std::vector<SurfacePatch> surface_patches(const Scene& scene, const Mesh& mesh, const RayScene& rays,
                                          const PatchSettings& settings, PatchStats* stats) {
  const glm::dvec3 bound = irradiance_bound(scene, mesh);
  std::vector<std::vector<SurfacePatch>> per_triangle(mesh.triangles.size());
  std::vector<std::size_t> base(mesh.triangles.size(), 0), points(mesh.triangles.size(), 0);
  Progress progress("reference irradiance", mesh.triangles.size());
  parallel_for(mesh.triangles.size(), 64, [&](std::size_t begin, std::size_t end) {
    for (std::size_t i = begin; i < end; ++i) {
      const glm::uvec3 tri = mesh.triangles[i];
      TriangleContext t{scene, rays, {}, {}, {}, 0.0};
      for (int k = 0; k < 3; ++k) {
        t.vertices[k] = glm::dvec3(mesh.positions[tri[k]]);
        t.normals[k] = glm::dvec3(mesh.normals[tri[k]]);
      }
      const glm::dvec3 cross = glm::cross(t.vertices[1] - t.vertices[0], t.vertices[2] - t.vertices[0]);
      const double area = 0.5 * glm::length(cross) * scene.mm_per_unit * scene.mm_per_unit;
      if (!(area > 0.0)) continue;  // a zero-area face holds no surface
      t.geometric_normal = glm::normalize(cross);
      t.mm2_per_barycentric_area = area;
      double longest = 0.0;
      for (int k = 0; k < 3; ++k) longest = std::max(longest, glm::length(t.vertices[(k + 1) % 3] - t.vertices[k]));
      const int n = std::clamp(static_cast<int>(std::ceil(longest * scene.mm_per_unit / settings.edge_mm)), 1, 4096);
      auto grid = [n](int a, int b) { return glm::dvec3(double(n - a - b) / n, double(a) / n, double(b) / n); };
      for (int a = 0; a < n; ++a)
        for (int b = 0; a + b < n; ++b) {
          refine(t, {grid(a, b), grid(a + 1, b), grid(a, b + 1)}, 0, settings, bound, per_triangle[i], points[i]);
          if (a + b + 1 < n)
            refine(t, {grid(a + 1, b), grid(a + 1, b + 1), grid(a, b + 1)}, 0, settings, bound, per_triangle[i], points[i]);
        }
      base[i] = static_cast<std::size_t>(n) * n;
    }
  }, &progress);
  std::vector<SurfacePatch> patches;
  PatchStats s;
  s.edge_mm = settings.edge_mm;
  for (std::size_t i = 0; i < per_triangle.size(); ++i) {
    s.base_patches += base[i];
    s.irradiance_points += points[i];
    patches.insert(patches.end(), per_triangle[i].begin(), per_triangle[i].end());
  }
  for (const SurfacePatch& p : patches)
    for (const glm::dvec3& e : p.corner_irradiance) s.max_irradiance = glm::max(s.max_irradiance, e);
  s.patches = patches.size();
  if (stats) *stats = s;
  return patches;
}

}  // namespace sss
