#include "host/scene/procedural.h"
#include "host/support/errors.h"

#include <cmath>
#include <functional>
#include <numbers>
#include <stdexcept>

namespace sss {
namespace {

using Profile = std::function<double(double)>;

// Closed surface of revolution about the x axis: the profile (axial(t), radius(t)) for t in
// [0, 1], with radius(0) = radius(1) = 0 at the two poles.
Mesh revolve(const Profile& axial, const Profile& radius, int segments, int rings) {
  Mesh mesh;
  mesh.positions.push_back({static_cast<float>(axial(0.0)), 0.0f, 0.0f});
  for (int j = 1; j < rings; ++j) {
    const double t = static_cast<double>(j) / rings;
    const double rho = radius(t);
    for (int i = 0; i < segments; ++i) {
      const double phi = 2.0 * std::numbers::pi * i / segments;
      mesh.positions.push_back({static_cast<float>(axial(t)), static_cast<float>(rho * std::cos(phi)),
                                static_cast<float>(rho * std::sin(phi))});
    }
  }
  mesh.positions.push_back({static_cast<float>(axial(1.0)), 0.0f, 0.0f});
  const unsigned last = static_cast<unsigned>(mesh.positions.size() - 1);
  auto ring_vertex = [&](int j, int i) { return static_cast<unsigned>(1 + (j - 1) * segments + (i % segments)); };
  for (int i = 0; i < segments; ++i) {
    mesh.triangles.push_back({0u, ring_vertex(1, i + 1), ring_vertex(1, i)});
    mesh.triangles.push_back({last, ring_vertex(rings - 1, i), ring_vertex(rings - 1, i + 1)});
  }
  for (int j = 1; j + 1 < rings; ++j) {
    for (int i = 0; i < segments; ++i) {
      const unsigned a = ring_vertex(j, i), b = ring_vertex(j, i + 1);
      const unsigned c = ring_vertex(j + 1, i), d = ring_vertex(j + 1, i + 1);
      mesh.triangles.push_back({a, b, d});
      mesh.triangles.push_back({a, d, c});
    }
  }
  mesh.normals = area_weighted_normals(mesh);
  return mesh;
}

// One face of a box: a (resolution x resolution) grid spanning origin + [0,1] u + [0,1] v,
// with its own vertices so that the edges stay sharp.
void add_grid_face(Mesh& mesh, glm::vec3 origin, glm::vec3 u, glm::vec3 v, int resolution) {
  const unsigned base = static_cast<unsigned>(mesh.positions.size());
  const glm::vec3 normal = glm::normalize(glm::cross(u, v));
  for (int j = 0; j <= resolution; ++j)
    for (int i = 0; i <= resolution; ++i) {
      mesh.positions.push_back(origin + u * (static_cast<float>(i) / resolution) + v * (static_cast<float>(j) / resolution));
      mesh.normals.push_back(normal);
    }
  const unsigned row = static_cast<unsigned>(resolution + 1);
  for (int j = 0; j < resolution; ++j)
    for (int i = 0; i < resolution; ++i) {
      const unsigned a = base + j * row + i;
      mesh.triangles.push_back({a, a + 1, a + row + 1});
      mesh.triangles.push_back({a, a + row + 1, a + row});
    }
}

Mesh make_slab(double width, double thickness, int resolution) {
  Mesh mesh;
  const float w = static_cast<float>(width), h = static_cast<float>(thickness);
  const glm::vec3 lo(-0.5f * w, -0.5f * w, -0.5f * h);
  const glm::vec3 ex(w, 0, 0), ey(0, w, 0), ez(0, 0, h);
  const int thin = std::max(1, static_cast<int>(std::round(resolution * thickness / width)));
  add_grid_face(mesh, lo + ez, ex, ey, resolution);    // +z
  add_grid_face(mesh, lo, ey, ex, resolution);         // -z
  add_grid_face(mesh, lo, ez, ey, thin);               // -x (coarser: the thin sides)
  add_grid_face(mesh, lo + ex, ey, ez, thin);          // +x
  add_grid_face(mesh, lo, ex, ez, thin);               // -y
  add_grid_face(mesh, lo + ey, ez, ex, thin);          // +y
  return mesh;
}

}  // namespace

Mesh make_shape(const Shape& shape) {
  if (!(shape.size > 0.0)) throw InputError("shape.size must be > 0");
  if (shape.resolution < 3 || shape.resolution > 4096) throw InputError("shape.resolution must be in [3, 4096]");
  if (shape.type == "bulb") {
    // Thick near t = 0.3, tapering towards the tip at t = 1.
    const double length = shape.size, r0 = 0.23 * shape.size;
    return revolve([length](double t) { return length * (t - 0.5); },
                   [r0](double t) { return r0 * std::sqrt(std::sin(std::numbers::pi * t)) * (1.0 - 0.8 * t); },
                   shape.resolution, shape.resolution * 3 / 2);
  }
  if (shape.type == "sphere") {
    const double radius = shape.size;
    return revolve([radius](double t) { return -radius * std::cos(std::numbers::pi * t); },
                   [radius](double t) { return radius * std::sin(std::numbers::pi * t); },
                   shape.resolution, shape.resolution / 2);
  }
  if (shape.type == "slab") {
    if (!(shape.thickness > 0.0)) throw InputError("shape.thickness must be > 0");
    return make_slab(shape.size, shape.thickness, shape.resolution);
  }
  throw InputError("unknown shape type '" + shape.type + "' (known: bulb, sphere, slab)");
}

}  // namespace sss
