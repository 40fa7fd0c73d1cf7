#include "host/scene/frame.h"

#include "host/scene/procedural.h"
#include "host/support/stopwatch.h"

#include <chrono>
#include <limits>
#include <utility>

namespace sss {
PreparedFrame prepare_frame(const Scene& scene) {
  PreparedFrame frame;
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

SampledSurface sample_surface(const PreparedFrame& frame, SampleSet samples) {
  std::vector<float> coverage = frame.rays->coverage(samples, frame.scene.lights);
  return {std::move(samples), std::move(coverage)};
}

}  // namespace sss
