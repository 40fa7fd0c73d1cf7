// The Embree 3 scene of one mesh: primary rays from a pinhole camera give the pixel records
// (x_out, N_out, w_out) that pass 2 consumes; occlusion rays give the fraction of each STL
// sample's area every light reaches, which pass 1 consumes.
#pragma once

#include "host/scene/mesh.h"
#include "host/scene/sampling.h"
#include "host/scene/scene.h"

#include <embree3/rtcore.h>

#include <cstdint>
#include <vector>

namespace sss {

// A visible surface point seen through one pixel.
struct PixelHit {
  uint32_t pixel;      // y * width + x
  glm::vec3 position;  // x_out
  glm::vec3 normal;    // N_out: interpolated vertex normal (geometric normal where that is zero)
  glm::vec3 view;      // w_out: unit vector from x_out towards the eye
};

class RayScene {
 public:
  explicit RayScene(const Mesh& mesh);  // builds the BVH; throws on an Embree error
  ~RayScene();
  RayScene(const RayScene&) = delete;
  RayScene& operator=(const RayScene&) = delete;

  // One primary ray per pixel centre, in parallel; the hits in pixel order.
  std::vector<PixelHit> trace_camera(const Camera& camera) const;

  // True when the segment from `origin` (offset along `normal` against self-hits) towards the
  // light is unblocked.
  bool light_visible(glm::vec3 origin, glm::vec3 normal, const Light& light) const;

  // For each sample and light (sample-major), the fraction of the sample's coverage points that
  // see the light; a point whose normal faces away from it does not (its own surface occludes it).
  std::vector<float> coverage(const SampleSet& samples, const std::vector<Light>& lights) const;

 private:
  const Mesh& mesh_;
  RTCDevice device_ = nullptr;
  RTCScene scene_ = nullptr;
  float offset_ = 1e-4f;
};

}  // namespace sss
