// What every mode of a frame shares: the scene, the loaded mesh, the Embree scene and the pixel
// records from the primary rays, and the per-pixel subsurface term each mode computes.
#pragma once

#include "host/scene/mesh.h"
#include "host/scene/ray_scene.h"
#include "host/scene/sampling.h"
#include "host/scene/scene.h"

#include <nlohmann/json.hpp>

#include <memory>
#include <string>
#include <vector>

namespace sss {

struct PreparedFrame {
  Scene scene;
  Mesh mesh;
  std::unique_ptr<RayScene> rays;
  std::vector<PixelHit> pixels;
  double load_ms = 0.0, bvh_ms = 0.0, primary_ms = 0.0;
};

// Loads the mesh (file or built-in shape), applies the transform, builds the BVH and traces the
// camera. Throws std::runtime_error / MeshError naming the input.
PreparedFrame prepare_frame(const Scene& scene);

// The subsurface term L_sss (eq. (1)) for each pixel record, and what it cost.
struct SubsurfaceResult {
  std::vector<glm::vec3> radiance;  // one per PreparedFrame::pixels entry
  std::vector<glm::vec3> radiance_error;  // reference mode: the estimated error of each radiance
  nlohmann::json reference;               // reference mode: resolution, work, estimated error
  int stl_count = 0;
  int asl_count = 0;
  int asl_overflow = 0;
  int virtual_points = 0;
  std::string sampling;
  int grid_cells = 0;
  int table_size = 0;
  double table_range_mm = 0.0;
  double footprint_sigma_mm = 0.0;  // of the table's footprint (0: point samples)
  double near_field_radius_mm = 0.0;  // the table holds Rd's far field beyond it (0: all of Rd)
  double mean_sample_spacing_mm = 0.0;  // sqrt of the STL's mean area
  double pass1_ms = 0.0, pass2_ms = 0.0;
  // The kernel modes' pass 1 in parts: building the STL (per mesh), the Rd table (per material),
  // and the rest - occlusion rays, sampler, compactor - that every frame pays.
  double stl_ms = 0.0, rd_table_ms = 0.0, pass1_per_frame_ms = 0.0;
};

// Samples (x_in, N_in, area) with the coverage V of every light: coverage[i * lights + l] is the
// fraction of sample i's coverage points that light l reaches.
struct SampledSurface {
  SampleSet samples;
  std::vector<float> coverage;
};
// The set is taken, not copied: a frame pays only for its coverage rays.
SampledSurface sample_surface(const PreparedFrame& frame, SampleSet samples);

}  // namespace sss
