// Building the Sampling Target List (paper 2.2, 3.3 and 4.1.1): which surface points pass 1
// samples, and the area each stands for.
#pragma once

#include "host/scene/mesh.h"
#include "host/scene/scene.h"

#include <string>
#include <vector>

namespace sss {

struct SampleSet {
  std::vector<glm::vec3> positions;
  std::vector<glm::vec3> normals;
  std::vector<double> areas;  // scene units^2; they sum to the mesh's surface area
  double surface_area = 0.0;  // the mesh's (scene units^2)
  // Points spread over each sample's area (sample i's from coverage_offsets[i] up to
  // coverage_offsets[i + 1]), from which the host's occlusion rays measure the fraction of the
  // area each light reaches (hls/kernels/sampler.h).
  std::vector<glm::vec3> coverage_positions, coverage_normals;
  std::vector<int> coverage_offsets;
  int virtual_points = 0;     // how many of them are not mesh vertices
  std::string strategy;       // the strategy actually used (auto resolves to linear or grid)
  int grid_cells = 0;         // cells per axis, for the grid strategies
  int groups = 0;             // number of non-empty groups, for the grouped strategies
};

// The paper's strategies, up to params.stl_capacity points:
// - all vertices when they fit (whatever the strategy), plus, when params.virtual_points is set
//   and the vertices fill at most half the capacity, virtual points up to it (distributed by area,
//   then relaxed into the gaps);
// - otherwise linear (the first vertices in file order), random (seeded), or one of the grouped
//   strategies - grid (N cells per axis), normal (2 k^2 latitude-longitude bins), grid+normal -
//   which pick round-robin from the groups (seeded random order inside each group);
// - auto: grid with the largest N whose non-empty cells fit in the capacity (the paper's choice).
// Subsampled sets are then relaxed (params.relaxation_steps of Lloyd's algorithm on the surface):
// each sample moves to the centre of the area it stands for and takes the mean direction of that
// area's normals; of the virtual points, only they move.
// Areas: every element of a dense deterministic subdivision of the surface (about 32 per sample,
// or the mesh's own triangles where they are finer)
// goes to the nearest chosen point whose normal agrees, so the areas sum to the surface area
// whatever the count, without the noise of a few random or vertex elements per sample.
// Coverage points: params.coverage_rays of each sample's elements, or a vertex's own point.
SampleSet build_sample_set(const Mesh& mesh, const AlgorithmParams& params);

// build_sample_set in its two steps: the points (with the normals they start from), then the area
// each stands for and its coverage points, which moves them (Lloyd's steps). Between the two the
// count and the surface area, and so the samples' mean spacing, are known.
struct PickedSamples {
  SampleSet set;                  // positions, normals, surface area, strategy; no areas yet
  std::size_t first_movable = 0;  // the samples before it stay where they are (vertices among virtual points)
  bool vertex_areas = false;      // every vertex, each with its own one-third area
};
PickedSamples pick_samples(const Mesh& mesh, const AlgorithmParams& params);
SampleSet measure_sample_areas(const Mesh& mesh, PickedSamples picked, int relaxation_steps, int coverage_rays);

// Every vertex with its own one-third area; for meshes with fewer vertices than `minimum_points`,
// virtual points fill up to it (relaxed into the gaps between the vertices) as in build_sample_set.
SampleSet all_vertices(const Mesh& mesh, int minimum_points, uint64_t seed, int relaxation_steps, int coverage_rays);

// Latitude-longitude bin of a unit normal among 2 k^2 bins (k polar, 2k azimuthal).
int normal_bin(glm::vec3 normal, int k);

}  // namespace sss
