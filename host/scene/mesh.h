// Triangle meshes: loading (PLY ascii / binary little and big endian, OBJ), validation,
// area-weighted vertex normals and per-vertex areas.
#pragma once

#include "host/support/errors.h"

#include <glm/glm.hpp>

#include <array>

#include <limits>
#include <stdexcept>
#include <string>
#include <vector>

namespace sss {

struct Mesh {
  std::vector<glm::vec3> positions;
  std::vector<glm::vec3> normals;     // one per vertex, unit length (zero only for isolated vertices)
  std::vector<glm::uvec3> triangles;  // counter-clockwise seen from outside
};

// Raised for unreadable or malformed input; what() names the file and the problem.
class MeshError : public InputError {
 public:
  using InputError::InputError;
};

// Loads a PLY or OBJ file (chosen by extension, case-insensitive). Polygons with more than three
// corners are fan-triangulated. Normals from the file are used when every vertex has one (and are
// normalised); otherwise area-weighted vertex normals are computed. Throws MeshError.
Mesh load_mesh(const std::string& path);

// Checks indices are in range and coordinates finite; throws MeshError naming `what`.
void validate_mesh(const Mesh& mesh, const std::string& what);

// Sum over incident triangles of the (unnormalised) cross product, normalised: the
// area-weighted vertex normal. Vertices on no triangle, or whose incident faces cancel,
// get a zero normal.
std::vector<glm::vec3> area_weighted_normals(const Mesh& mesh);

// One third of the area of every incident triangle: the vertex areas sum to the surface area.
std::vector<double> vertex_areas(const Mesh& mesh);

double surface_area(const Mesh& mesh);

// The axis-aligned box of a set of points (lo > hi in every axis when there are none).
struct BoundingBox {
  glm::vec3 lo{std::numeric_limits<float>::max()}, hi{-std::numeric_limits<float>::max()};
  glm::vec3 centre() const { return 0.5f * (lo + hi); }
  float largest_extent() const { return glm::max(hi.x - lo.x, glm::max(hi.y - lo.y, hi.z - lo.z)); }
};
BoundingBox bounding_box(const std::vector<glm::vec3>& points);

// The point with barycentric coordinates b of a triangle, lifted off the flat face towards the
// smooth surface its vertex normals describe (Hanika, "Hacking the shadow terminator", Ray
// Tracing Gems II, ch. 4: the point projected onto each vertex's tangent plane where it lies below
// it, blended barycentrically). An occlusion ray from the flat face itself, at a point that the
// shading normal turns towards a light near the terminator, would be shadowed by the
// neighbouring faces.
glm::dvec3 smooth_surface_point(const std::array<glm::dvec3, 3>& vertices, const std::array<glm::dvec3, 3>& normals,
                                glm::dvec3 b);

// Applies a 4x4 affine transform to positions and (inverse-transpose) to normals.
void transform_mesh(Mesh& mesh, const glm::mat4& transform);

}  // namespace sss
