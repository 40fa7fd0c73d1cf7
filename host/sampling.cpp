#include "host/sampling.h"

#include "host/parallel.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <numbers>
#include <numeric>
#include <random>
#include <stdexcept>

namespace sss {
namespace {

struct AreaElements {
  std::vector<glm::vec3> positions;
  std::vector<glm::vec3> normals;
  std::vector<double> areas;
};

// `count` points on the surface with probability proportional to area: systematic sampling of the
// cumulative face area (so every face gets its share within one point), uniform inside a face.
AreaElements surface_points(const Mesh& mesh, int count, uint64_t seed) {
  AreaElements points;
  std::vector<double> cumulative(mesh.triangles.size());
  double total = 0.0;
  for (std::size_t t = 0; t < mesh.triangles.size(); ++t) {
    const glm::uvec3 tri = mesh.triangles[t];
    total += 0.5 * glm::length(glm::cross(mesh.positions[tri.y] - mesh.positions[tri.x],
                                          mesh.positions[tri.z] - mesh.positions[tri.x]));
    cumulative[t] = total;
  }
  if (!(total > 0.0) || count <= 0) return points;
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> uniform(0.0, 1.0);
  const double offset = uniform(rng);
  std::size_t face = 0;
  for (int k = 0; k < count; ++k) {
    const double target = (k + offset) * total / count;
    while (face + 1 < cumulative.size() && cumulative[face] < target) ++face;
    const glm::uvec3 tri = mesh.triangles[face];
    double a = uniform(rng), b = uniform(rng);
    if (a + b > 1.0) a = 1.0 - a, b = 1.0 - b;  // fold the square onto the triangle
    const glm::vec3 p0 = mesh.positions[tri.x], p1 = mesh.positions[tri.y], p2 = mesh.positions[tri.z];
    points.positions.push_back(p0 + static_cast<float>(a) * (p1 - p0) + static_cast<float>(b) * (p2 - p0));
    glm::vec3 n = (1.0f - static_cast<float>(a + b)) * mesh.normals[tri.x] + static_cast<float>(a) * mesh.normals[tri.y] +
                  static_cast<float>(b) * mesh.normals[tri.z];
    if (!(glm::length(n) > 0.0f)) n = glm::cross(p1 - p0, p2 - p0);
    points.normals.push_back(glm::length(n) > 0.0f ? glm::normalize(n) : glm::vec3(0.0f));
    points.areas.push_back(total / count);
  }
  return points;
}

AreaElements vertex_elements(const Mesh& mesh) {
  return {mesh.positions, mesh.normals, vertex_areas(mesh)};
}

// Gives each element's area to the nearest sample whose normal is within 90 degrees of the
// element's (so that area does not leak through a thin wall), or the nearest one at all.
std::vector<double> nearest_sample_areas(const AreaElements& elements, const std::vector<glm::vec3>& positions,
                                         const std::vector<glm::vec3>& normals) {
  std::vector<int> owner(elements.positions.size(), 0);
  parallel_for(elements.positions.size(), 256, [&](std::size_t begin, std::size_t end) {
    for (std::size_t e = begin; e < end; ++e) {
      float best_agreeing = std::numeric_limits<float>::max(), best_any = best_agreeing;
      int agreeing = -1, any = 0;
      for (std::size_t s = 0; s < positions.size(); ++s) {
        const glm::vec3 d = positions[s] - elements.positions[e];
        const float d2 = glm::dot(d, d);
        if (d2 < best_any) best_any = d2, any = static_cast<int>(s);
        if (d2 < best_agreeing && glm::dot(normals[s], elements.normals[e]) > 0.0f)
          best_agreeing = d2, agreeing = static_cast<int>(s);
      }
      owner[e] = agreeing >= 0 ? agreeing : any;
    }
  });
  std::vector<double> areas(positions.size(), 0.0);
  for (std::size_t e = 0; e < owner.size(); ++e) areas[owner[e]] += elements.areas[e];
  return areas;
}

struct Grid {
  glm::vec3 lo;
  glm::vec3 cell;
  int cells;
  int index(glm::vec3 p) const {
    glm::ivec3 c = glm::ivec3(glm::floor((p - lo) / cell));
    c = glm::clamp(c, glm::ivec3(0), glm::ivec3(cells - 1));
    return (c.z * cells + c.y) * cells + c.x;
  }
};

Grid make_grid(const Mesh& mesh, int cells) {
  glm::vec3 lo(std::numeric_limits<float>::max()), hi(-std::numeric_limits<float>::max());
  for (glm::vec3 p : mesh.positions) lo = glm::min(lo, p), hi = glm::max(hi, p);
  const glm::vec3 extent = glm::max(hi - lo, glm::vec3(1e-30f));
  return {lo, extent / static_cast<float>(cells), cells};
}

int occupied_cells(const Mesh& mesh, int cells) {
  const Grid grid = make_grid(mesh, cells);
  std::vector<int> keys;
  keys.reserve(mesh.positions.size());
  for (glm::vec3 p : mesh.positions) keys.push_back(grid.index(p));
  std::sort(keys.begin(), keys.end());
  return static_cast<int>(std::unique(keys.begin(), keys.end()) - keys.begin());
}

// The largest N (cells per axis) whose occupied cells fit in `capacity`.
int largest_fitting_grid(const Mesh& mesh, int capacity) {
  int best = 1;
  for (int n = 1; n <= 512; ++n) {
    const int occupied = occupied_cells(mesh, n);
    if (occupied <= capacity) best = n;
    if (occupied > 2 * capacity) break;
  }
  return best;
}

int normal_k(int bins) {
  const int k = static_cast<int>(std::lround(std::sqrt(bins / 2.0)));
  if (k < 1 || 2 * k * k != bins)
    throw std::runtime_error("normal_bins must be 2 k^2 (2, 8, 18, 32, ...), got " + std::to_string(bins));
  return k;
}

// Round-robin over the groups, a seeded random order inside each group.
std::vector<int> pick_from_groups(const std::vector<long long>& group_of, int capacity, uint64_t seed, int& groups_out) {
  std::map<long long, std::vector<int>> groups;
  for (std::size_t v = 0; v < group_of.size(); ++v) groups[group_of[v]].push_back(static_cast<int>(v));
  groups_out = static_cast<int>(groups.size());
  std::mt19937_64 rng(seed);
  std::vector<std::vector<int>*> order;
  for (auto& [key, members] : groups) {
    std::shuffle(members.begin(), members.end(), rng);
    order.push_back(&members);
  }
  std::vector<int> picked;
  for (std::size_t round = 0; static_cast<int>(picked.size()) < capacity; ++round) {
    bool any = false;
    for (std::vector<int>* members : order) {
      if (round >= members->size()) continue;
      any = true;
      picked.push_back((*members)[round]);
      if (static_cast<int>(picked.size()) == capacity) break;
    }
    if (!any) break;
  }
  return picked;
}

}  // namespace

int normal_bin(glm::vec3 normal, int k) {
  const float theta = std::acos(std::clamp(normal.z, -1.0f, 1.0f));                // [0, pi]
  const float phi = std::atan2(normal.y, normal.x) + std::numbers::pi_v<float>;   // [0, 2 pi]
  const int i = std::min(k - 1, static_cast<int>(theta / std::numbers::pi_v<float> * k));
  const int j = std::min(2 * k - 1, static_cast<int>(phi / (2.0f * std::numbers::pi_v<float>) * 2 * k));
  return i * 2 * k + j;
}

SampleSet all_vertices(const Mesh& mesh, int minimum_points, uint64_t seed) {
  SampleSet set;
  set.strategy = "all";
  set.positions = mesh.positions;
  set.normals = mesh.normals;
  const int missing = minimum_points - static_cast<int>(mesh.positions.size());
  if (missing <= 0) {
    set.areas = vertex_areas(mesh);
    return set;
  }
  const AreaElements virtual_points = surface_points(mesh, missing, seed);
  set.positions.insert(set.positions.end(), virtual_points.positions.begin(), virtual_points.positions.end());
  set.normals.insert(set.normals.end(), virtual_points.normals.begin(), virtual_points.normals.end());
  set.virtual_points = static_cast<int>(virtual_points.positions.size());
  // The vertices' own one-thirds are lumps too coarse for a sparse mesh: measure the areas with a
  // dense area-distributed set of elements instead.
  set.areas = nearest_sample_areas(surface_points(mesh, 8 * static_cast<int>(set.positions.size()), seed + 1),
                                   set.positions, set.normals);
  return set;
}

SampleSet build_sample_set(const Mesh& mesh, const AlgorithmParams& params) {
  const int capacity = params.stl_capacity;
  const int vertex_count = static_cast<int>(mesh.positions.size());
  if (vertex_count <= capacity) {
    SampleSet set = all_vertices(mesh, params.virtual_points ? capacity : 0, params.seed);
    set.strategy = set.virtual_points > 0 ? "all+virtual" : "all";
    return set;
  }
  SampleSet set;
  std::vector<int> picked;
  SamplingStrategy strategy = params.strategy == SamplingStrategy::Auto ? SamplingStrategy::Grid : params.strategy;
  set.strategy = strategy_name(strategy);
  if (strategy == SamplingStrategy::Linear) {
    picked.resize(capacity);
    std::iota(picked.begin(), picked.end(), 0);
  } else if (strategy == SamplingStrategy::Random) {
    std::vector<int> all(vertex_count);
    std::iota(all.begin(), all.end(), 0);
    std::mt19937_64 rng(params.seed);
    for (int i = 0; i < capacity; ++i) std::swap(all[i], all[i + std::uniform_int_distribution<int>(0, vertex_count - 1 - i)(rng)]);
    picked.assign(all.begin(), all.begin() + capacity);
  } else {
    std::vector<long long> group_of(vertex_count, 0);
    const bool by_position = strategy != SamplingStrategy::Normal;
    const bool by_normal = strategy != SamplingStrategy::Grid;
    const int k = by_normal ? normal_k(params.normal_bins) : 1;
    if (by_position) {
      set.grid_cells = params.grid_cells > 0 ? params.grid_cells : largest_fitting_grid(mesh, capacity);
      const Grid grid = make_grid(mesh, set.grid_cells);
      for (int v = 0; v < vertex_count; ++v) group_of[v] = grid.index(mesh.positions[v]);
    }
    if (by_normal)
      for (int v = 0; v < vertex_count; ++v) group_of[v] = group_of[v] * (2 * k * k) + normal_bin(mesh.normals[v], k);
    picked = pick_from_groups(group_of, capacity, params.seed, set.groups);
  }
  for (int v : picked) {
    set.positions.push_back(mesh.positions[v]);
    set.normals.push_back(mesh.normals[v]);
  }
  set.areas = nearest_sample_areas(vertex_elements(mesh), set.positions, set.normals);
  return set;
}

}  // namespace sss
