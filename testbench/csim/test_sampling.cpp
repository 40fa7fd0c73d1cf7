// The STL strategies: capacities, area weights that sum to the surface area, reproducibility.
#include "host/scene/procedural.h"
#include "host/scene/sampling.h"

#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <limits>
#include <numeric>

using namespace sss;

namespace {

double total(const std::vector<double>& areas) { return std::accumulate(areas.begin(), areas.end(), 0.0); }

Mesh fine_bulb() {
  Shape shape;
  shape.type = "bulb";
  shape.size = 30.0;
  shape.resolution = 72;  // 72 x 108 rings: about 7,700 vertices
  return make_shape(shape);
}

}  // namespace

TEST_CASE("sampling: every strategy fills the capacity and its areas sum to the surface area", "[sampling]") {
  const Mesh mesh = fine_bulb();
  const double area = surface_area(mesh);
  for (const char* name : {"auto", "linear", "random", "grid", "normal", "grid+normal"}) {
    for (int capacity : {100, 1000}) {
      AlgorithmParams params;
      params.strategy = parse_strategy(name);
      params.stl_capacity = capacity;
      const SampleSet set = build_sample_set(mesh, params);
      INFO(name << " capacity " << capacity);
      CHECK(static_cast<int>(set.positions.size()) <= capacity);
      CHECK(set.positions.size() == set.areas.size());
      CHECK(total(set.areas) == Approx(area).epsilon(1e-6));
      if (std::string(name) != "normal") CHECK(static_cast<int>(set.positions.size()) == capacity);
    }
  }
}

TEST_CASE("sampling: the automatic grid is the largest whose occupied cells fit", "[sampling]") {
  const Mesh mesh = fine_bulb();
  AlgorithmParams params;
  params.stl_capacity = 500;
  const SampleSet set = build_sample_set(mesh, params);
  CHECK(set.strategy == "grid");
  CHECK(set.groups <= 500);
  params.grid_cells = set.grid_cells + 1;
  params.strategy = SamplingStrategy::Grid;
  CHECK(build_sample_set(mesh, params).groups > 500);
}

TEST_CASE("sampling: a sparse mesh gets virtual points spread by area", "[sampling]") {
  Shape shape;
  shape.type = "slab";
  shape.size = 2.0;
  shape.thickness = 1.0;
  shape.resolution = 3;
  const Mesh mesh = make_shape(shape);  // a few dozen vertices
  AlgorithmParams params;
  params.stl_capacity = 2000;
  const SampleSet set = build_sample_set(mesh, params);
  CHECK(static_cast<int>(set.positions.size()) == 2000);
  CHECK(set.virtual_points == 2000 - static_cast<int>(mesh.positions.size()));
  CHECK(total(set.areas) == Approx(2.0 * 2.0 * 2 + 4 * 2.0 * 1.0).epsilon(1e-6));  // box area, closed form
  // Spread by area: no sample stands for more than a few times its even share.
  const double share = surface_area(mesh) / set.positions.size();
  for (double a : set.areas) CHECK(a < 8.0 * share);
  params.virtual_points = false;
  CHECK(build_sample_set(mesh, params).positions.size() == mesh.positions.size());
}

TEST_CASE("sampling: seeded strategies are reproducible and the seed matters", "[sampling]") {
  const Mesh mesh = fine_bulb();
  AlgorithmParams params;
  params.strategy = SamplingStrategy::Random;
  params.stl_capacity = 300;
  const SampleSet a = build_sample_set(mesh, params), b = build_sample_set(mesh, params);
  CHECK(a.positions == b.positions);
  params.seed = 2;
  CHECK(build_sample_set(mesh, params).positions != a.positions);
}

TEST_CASE("sampling: the sample set is the same whatever the number of threads", "[sampling]") {
  // Sums over each sample's area run in parallel over the samples; they must add the same terms
  // in the same order as one loop, or the relaxed positions, areas and coverage points would
  // depend on the machine.
  const Mesh mesh = fine_bulb();
  AlgorithmParams params;
  params.stl_capacity = 500;  // subsampled: relaxation steps, mean normals and 8 coverage points a sample
  setenv("SSS_THREADS", "1", 1);
  const SampleSet one = build_sample_set(mesh, params);
  setenv("SSS_THREADS", "3", 1);
  const SampleSet three = build_sample_set(mesh, params);
  unsetenv("SSS_THREADS");
  REQUIRE(one.coverage_positions.size() > one.positions.size());
  CHECK(one.positions == three.positions);
  CHECK(one.normals == three.normals);
  CHECK(one.areas == three.areas);
  CHECK(one.coverage_positions == three.coverage_positions);
  CHECK(one.coverage_offsets == three.coverage_offsets);
}

TEST_CASE("sampling: normal bins must be 2 k^2", "[sampling]") {
  const Mesh mesh = fine_bulb();
  AlgorithmParams params;
  params.strategy = SamplingStrategy::Normal;
  params.stl_capacity = 100;
  params.normal_bins = 10;
  REQUIRE_THROWS_WITH(build_sample_set(mesh, params), Catch::Contains("2 k^2"));
  CHECK(normal_bin({0, 0, 1}, 2) != normal_bin({0, 0, -1}, 2));
}

TEST_CASE("sampling: a subsampled sample takes the mean normal direction of its area, not its vertex's bump", "[sampling]") {
  // A flat square whose vertex normals lean 30 degrees one way or the other in a checkerboard (a
  // scanned surface's bumps at the scale of its triangles): the mean over any sample's area of
  // many vertices is the plane's normal, whatever vertex the grid strategy picked.
  const int n = 64;
  Mesh mesh;
  const float lean = std::sin(0.5236f), up = std::cos(0.5236f);
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < n; ++i) {
      mesh.positions.push_back({static_cast<float>(i), static_cast<float>(j), 0.0f});
      const float sign = (i + j) % 2 ? 1.0f : -1.0f;
      mesh.normals.push_back({sign * lean, 0.0f, up});
    }
  for (int j = 0; j + 1 < n; ++j)
    for (int i = 0; i + 1 < n; ++i) {
      const unsigned v = static_cast<unsigned>(j * n + i);
      mesh.triangles.push_back({v, v + 1, v + n + 1});
      mesh.triangles.push_back({v, v + n + 1, v + n});
    }
  for (int steps : {0, 3}) {
    AlgorithmParams params;
    params.stl_capacity = 256;  // about 16 vertices a sample
    params.relaxation_steps = steps;
    const SampleSet set = build_sample_set(mesh, params);
    REQUIRE(set.positions.size() > 100);
    int upright = 0;
    for (const glm::vec3& normal : set.normals) upright += normal.z > std::cos(0.0873f);  // within 5 degrees
    INFO(steps << " relaxation steps: " << upright << " of " << set.normals.size() << " within 5 degrees of the plane's normal");
    CHECK(upright >= static_cast<int>(0.95 * set.normals.size()));
  }
}

TEST_CASE("sampling: a sample's area stays on one side of a fold, so its normal is that side's", "[sampling]") {
  // Two faces meeting at a 70 degree fold (a crease of a scanned statue, or the bunny's neck): an
  // area that took elements from both would be lit through a normal between them, 35 degrees off
  // either. The mesh's own normals blend over one triangle at the fold, a fifth of a sample's
  // width here, so a sample beside it may lean a few degrees, not tens.
  const int n = 64;
  const float step = 0.25f, fold = glm::radians(70.0f);
  const glm::vec3 flat(0.0f, 0.0f, 1.0f), rising(-std::sin(fold), 0.0f, std::cos(fold));
  Mesh mesh;
  for (int j = 0; j <= n; ++j)
    for (int i = 0; i <= 2 * n; ++i) {
      const float u = static_cast<float>(i - n) * step, y = static_cast<float>(j) * step;
      mesh.positions.push_back(i <= n ? glm::vec3(u, y, 0.0f) : glm::vec3(u * std::cos(fold), y, u * std::sin(fold)));
      mesh.normals.push_back(i < n ? flat : i > n ? rising : glm::normalize(flat + rising));
    }
  const unsigned row = 2 * n + 1;
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < 2 * n; ++i) {
      const unsigned v = static_cast<unsigned>(j) * row + static_cast<unsigned>(i);
      mesh.triangles.push_back({v, v + 1, v + row + 1});
      mesh.triangles.push_back({v, v + row + 1, v + row});
    }
  AlgorithmParams params;
  params.stl_capacity = 256;
  const SampleSet set = build_sample_set(mesh, params);
  REQUIRE(set.positions.size() > 100);
  int between = 0;
  for (const glm::vec3& normal : set.normals)
    between += std::max(glm::dot(normal, flat), glm::dot(normal, rising)) < std::cos(glm::radians(12.0f));
  INFO(between << " of " << set.normals.size() << " samples lean more than 12 degrees from both faces");
  CHECK(between == 0);
}

TEST_CASE("sampling: a sample's area does not depend on how the surface is triangulated, slivers included", "[sampling]") {
  // One square (33 x 33 vertices a quarter apart) triangulated three ways: two triangles a grid
  // square, with the other diagonal, and each row's strip as two fans of slivers up to the
  // square's width long. The vertices are the same, so the grid strategy picks the same ones and,
  // without relaxation, they stay; the surface is the same, so each sample's area must be too, up
  // to the elements' granularity along the borders between the samples' areas. Here a triangle is
  // about two elements and stays whole, an element 1/32 of a sample's area: the flipped diagonals
  // differ by up to 6 of them (19 %), the slivers, cut along their length, by 10 %. A sliver
  // given whole to the sample nearest its centroid moves a row's area along it: 69 % off.
  const int n = 33;
  const float step = 0.25f;
  Mesh regular;
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < n; ++i) {
      regular.positions.push_back({static_cast<float>(i) * step, static_cast<float>(j) * step, 0.0f});
      regular.normals.push_back({0.0f, 0.0f, 1.0f});
    }
  Mesh flipped = regular, slivers = regular;
  const unsigned row = n, last = n - 1;
  for (unsigned j = 0; j < last; ++j) {
    const unsigned bottom = j * row, top = bottom + row;
    for (unsigned i = 0; i < last; ++i) {
      regular.triangles.push_back({bottom + i, bottom + i + 1, top + i + 1});
      regular.triangles.push_back({bottom + i, top + i + 1, top + i});
      flipped.triangles.push_back({bottom + i, bottom + i + 1, top + i});
      flipped.triangles.push_back({bottom + i + 1, top + i + 1, top + i});
      slivers.triangles.push_back({bottom, top + i + 1, top + i});             // a fan from the strip's first bottom vertex
      slivers.triangles.push_back({top + last, bottom + i, bottom + i + 1});   // and one from its last top vertex
    }
  }
  AlgorithmParams params;
  params.stl_capacity = 64;
  params.relaxation_steps = 0;
  const SampleSet reference = build_sample_set(regular, params);
  REQUIRE(reference.positions.size() == 64);
  const double mean = total(reference.areas) / 64.0;
  for (const Mesh* other : {&flipped, &slivers}) {
    REQUIRE(surface_area(*other) == Approx(surface_area(regular)).epsilon(1e-6));
    const SampleSet set = build_sample_set(*other, params);
    REQUIRE(set.positions == reference.positions);
    double largest = 0.0;
    for (std::size_t s = 0; s < 64; ++s) largest = std::max(largest, std::abs(set.areas[s] - reference.areas[s]) / mean);
    INFO((other == &flipped ? "flipped diagonals" : "slivers") << ": largest difference " << 100.0 * largest << " % of the mean area");
    CHECK(largest < 0.25);
  }
}

TEST_CASE("sampling: each element goes to the nearest sample within its cone, as a brute-force search finds", "[sampling]") {
  // A second implementation of the areas' two passes without relaxation: every element against
  // every sample. On a bulb of 43,000 triangles at 200 samples every triangle is one element (its
  // centroid, its interpolated normal, its area). Most elements settle in their cell's
  // neighbourhood, some in the rings beyond it (searching from the third ring, or stopping a
  // search 20 % early, fails here). Not the linear strategy: its samples, the first
  // rings' vertices, all lie far from most elements, which then have samples at the same distance
  // to the last bit, settled differently by the two searches.
  // The vertices are moved by up to 0.005 (a fiftieth of their spacing) so that no element lies at
  // exactly the same distance from two samples, which the two searches would settle differently.
  Shape shape;
  shape.type = "bulb";
  shape.size = 30.0;
  shape.resolution = 120;
  Mesh mesh = make_shape(shape);
  uint64_t state = 1;
  for (glm::vec3& p : mesh.positions)
    for (int axis = 0; axis < 3; ++axis) {
      state = state * 6364136223846793005ull + 1442695040888963407ull;
      p[axis] += 0.01f * (static_cast<float>(state >> 40) / 16777216.0f - 0.5f);
    }
  constexpr std::size_t kSamples = 200;
  struct Element {
    glm::vec3 position, normal;
    double area;
  };
  std::vector<Element> elements;
  for (const glm::uvec3 t : mesh.triangles) {
    const glm::vec3 p0 = mesh.positions[t.x], p1 = mesh.positions[t.y], p2 = mesh.positions[t.z];
    const float third = static_cast<float>(1.0 / 3.0), rest = 1.0f - third - third;
    const glm::vec3 normal = rest * mesh.normals[t.x] + third * mesh.normals[t.y] + third * mesh.normals[t.z];
    elements.push_back({rest * p0 + third * p1 + third * p2, normal * (1.0f / std::sqrt(glm::dot(normal, normal))),
                        0.5 * glm::length(glm::cross(p1 - p0, p2 - p0))});
  }
  // Each element's nearest sample whose normal is within the cone, or the nearest at all; `ties`
  // counts the elements with two such samples at the same distance.
  int ties = 0;
  auto owners = [&](const std::vector<glm::vec3>& positions, const std::vector<glm::vec3>& normals, float min_cosine) {
    std::vector<int> owner;
    // The nearest sample of those seen, and the two smallest distances (equal: a tie).
    struct Nearest {
      int sample = -1;
      float d2 = std::numeric_limits<float>::infinity(), second_d2 = std::numeric_limits<float>::infinity();
      void see(int s, float distance2) {
        if (distance2 < d2) second_d2 = d2, d2 = distance2, sample = s;
        else if (distance2 < second_d2) second_d2 = distance2;
      }
    };
    for (const Element& e : elements) {
      Nearest agreeing, any;
      for (std::size_t s = 0; s < positions.size(); ++s) {
        const glm::vec3 d = positions[s] - e.position;
        const float d2 = glm::dot(d, d);
        any.see(static_cast<int>(s), d2);
        if (glm::dot(normals[s], e.normal) > min_cosine) agreeing.see(static_cast<int>(s), d2);
      }
      const Nearest& chosen = agreeing.sample >= 0 ? agreeing : any;
      if (chosen.d2 == chosen.second_d2) ++ties;
      owner.push_back(chosen.sample);
    }
    return owner;
  };
  // A sample's mean normal over its area; one without area keeps its normal.
  auto mean_normals = [&](const std::vector<int>& owner, std::vector<glm::vec3> normals) {
    std::vector<glm::dvec3> sum(normals.size(), glm::dvec3(0.0));
    for (std::size_t e = 0; e < elements.size(); ++e) sum[owner[e]] += elements[e].area * glm::dvec3(elements[e].normal);
    for (std::size_t s = 0; s < normals.size(); ++s)
      if (glm::length(sum[s]) > 0.0) normals[s] = glm::vec3(glm::normalize(sum[s]));
    return normals;
  };
  for (const char* strategy : {"grid", "random"}) {
    ties = 0;
    AlgorithmParams params;
    params.strategy = parse_strategy(strategy);
    params.stl_capacity = kSamples;
    params.relaxation_steps = 0;
    params.coverage_rays = 1;
    const SampleSet set = build_sample_set(mesh, params);
    REQUIRE(set.positions.size() == kSamples);
    // The samples' own vertices' normals, for the first pass (the bulb's vertices are distinct).
    std::vector<glm::vec3> vertex_normals;
    for (const glm::vec3 p : set.positions)
      vertex_normals.push_back(mesh.normals[std::find(mesh.positions.begin(), mesh.positions.end(), p) - mesh.positions.begin()]);
    const std::vector<glm::vec3> first_normals = mean_normals(owners(set.positions, vertex_normals, 0.0f), vertex_normals);
    const std::vector<int> owner = owners(set.positions, first_normals, 0.8f);
    std::vector<double> areas(kSamples, 0.0);
    for (std::size_t e = 0; e < elements.size(); ++e) areas[owner[e]] += elements[e].area;
    const std::vector<glm::vec3> normals = mean_normals(owner, first_normals);
    INFO(strategy);
    REQUIRE(ties == 0);
    REQUIRE(total(set.areas) == Approx(total(areas)).epsilon(1e-9));
    for (std::size_t s = 0; s < kSamples; ++s) {
      INFO("sample " << s);
      CHECK(set.areas[s] == Approx(areas[s]).epsilon(1e-9));
      CHECK(glm::dot(set.normals[s], normals[s]) > 1.0f - 1e-6f);
    }
  }
}
