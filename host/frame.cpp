#include "host/frame.h"

#include "host/procedural.h"

#include <chrono>
#include <limits>

namespace sss {
namespace {

double elapsed_ms(std::chrono::steady_clock::time_point since) {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - since).count();
}

}  // namespace

FrameInputs prepare_frame(const Scene& scene) {
  FrameInputs frame;
  frame.scene = scene;
  auto t0 = std::chrono::steady_clock::now();
  frame.mesh = scene.mesh_path.empty() ? make_shape(scene.shape) : load_mesh(scene.mesh_path);
  transform_mesh(frame.mesh, scene.transform);
  validate_mesh(frame.mesh, scene.mesh_path.empty() ? "shape '" + scene.shape.type + "'" : scene.mesh_path);
  frame.load_ms = elapsed_ms(t0);
  t0 = std::chrono::steady_clock::now();
  frame.rays = std::make_unique<RayScene>(frame.mesh);
  frame.bvh_ms = elapsed_ms(t0);
  t0 = std::chrono::steady_clock::now();
  frame.pixels = frame.rays->trace_camera(scene.camera);
  frame.primary_ms = elapsed_ms(t0);
  return frame;
}

double table_range_mm(const Scene& scene, const Mesh& mesh) {
  if (scene.algorithm.table_range_mm > 0.0) return scene.algorithm.table_range_mm;
  glm::vec3 lo(std::numeric_limits<float>::max()), hi(-std::numeric_limits<float>::max());
  for (glm::vec3 p : mesh.positions) lo = glm::min(lo, p), hi = glm::max(hi, p);
  const double extent_mm = glm::length(hi - lo) * scene.mm_per_unit;
  const double energy_mm = dipole_energy_radius(scene.material, 0.999);
  return std::max(std::min(energy_mm, extent_mm), 1e-9);
}

SampledSurface sample_surface(const FrameInputs& frame, const SampleSet& samples) {
  return {samples, frame.rays->visibility(samples.positions, samples.normals, frame.scene.lights)};
}

}  // namespace sss
