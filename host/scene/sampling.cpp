#include "host/scene/sampling.h"
#include "host/support/errors.h"

#include "host/support/parallel.h"

#include <algorithm>
#include <array>
#include <bit>
#include <cmath>
#include <cstring>
#include <limits>
#include <numbers>
#include <random>
#include <span>
#include <stdexcept>

#include <xsimd/xsimd.hpp>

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

// About `per_sample` elements for each of `samples` samples, deterministically: every triangle cut
// into n^2 equal sub-triangles, one element at each centroid with its exact area. Random elements
// would give each sample's area a Monte-Carlo error of 1/sqrt(elements per sample) (35 % at 8),
// which shows as blotches in the subsurface term. n is the nearest to sqrt(triangle's area /
// element's area), so that a mesh's triangles finer than the elements stay whole (the bunny at
// STL 2048 and 64 a sample: 49 elements a sample, not the 151 that n from the longest edge gave;
// the default configuration's error the same, some others' up to 0.5 points of p99 worse:
// docs/accuracy.md),
// and at least what keeps every sub-triangle's longest edge within two elements' edges, so that a
// sliver is cut along its length and not given whole to the sample nearest its centroid.
// The elements are numbered triangle by triangle and made again from the mesh wherever they are
// read (twice: once for their cells, once into their slots), not kept in arrays of their own.
class Subdivision {
 public:
  // `total`: the mesh's surface area.
  Subdivision(const Mesh& mesh, double total, std::size_t samples, int per_sample)
      : mesh_(mesh), cuts_(mesh.triangles.size(), 0), first_(mesh.triangles.size() + 1, 0) {
    if (!(total > 0.0) || samples == 0) return;
    // An equilateral element of edge h has 0.43 h^2 of area.
    const double element_area = total / (static_cast<double>(samples) * per_sample);
    const double edge = std::sqrt(element_area / 0.43);
    // Well inside both bounds (by far more than their rounding), a triangle stays whole without
    // the divisions and roots: round(sqrt(x)) <= 1 for x < 2.25, ceil(x) <= 1 for x <= 1.
    constexpr double kWholeArea = 2.2499;
    const float whole_length2 = static_cast<float>((2.0 * edge * 0.9999) * (2.0 * edge * 0.9999));
    parallel_for(cuts_.size(), 4096, [&](std::size_t begin, std::size_t end) {
      for (std::size_t t = begin; t < end; ++t) {
        const glm::uvec3 tri = mesh.triangles[t];
        const glm::vec3 p0 = mesh.positions[tri.x], p1 = mesh.positions[tri.y], p2 = mesh.positions[tri.z];
        const double area = triangle_area(p0, p1, p2);
        if (!(area > 0.0)) continue;  // degenerate: no elements
        const float longest2 = std::max({glm::dot(p1 - p0, p1 - p0), glm::dot(p2 - p1, p2 - p1), glm::dot(p0 - p2, p0 - p2)});
        if (area < kWholeArea * element_area && longest2 < whole_length2) {
          cuts_[t] = 1;
          continue;
        }
        // The root of the longest squared edge: the longest edge's length, with one square root.
        const double longest = std::sqrt(longest2);
        const double by_area = std::round(std::sqrt(area / element_area)), by_length = std::ceil(longest / (2.0 * edge));
        cuts_[t] = std::clamp(static_cast<int>(std::max(by_area, by_length)), 1, 256);
      }
    });
    for (std::size_t t = 0; t < cuts_.size(); ++t) first_[t + 1] = first_[t] + static_cast<std::size_t>(cuts_[t]) * cuts_[t];
  }

  std::size_t triangles() const { return cuts_.size(); }
  std::size_t elements() const { return first_.back(); }

  // Calls element(index, position, normal, area) for each element of triangle t, in their order;
  // without kNormals, the normal passed is zero (the cells need only the positions).
  template <bool kNormals, class Body>
  void for_each_element(std::size_t t, const Body& element) const {
    const int c = cuts_[t];
    if (c == 0) return;
    const glm::uvec3 tri = mesh_.triangles[t];
    const glm::vec3 p[3] = {mesh_.positions[tri.x], mesh_.positions[tri.y], mesh_.positions[tri.z]};
    const double area = triangle_area(p[0], p[1], p[2]);
    const double element_area = c == 1 ? area : area / (c * c);
    std::size_t next = first_[t];
    auto add = [&](double a, double b) {  // the element whose centroid has barycentrics (1-a-b, a, b)
      const float u = static_cast<float>(a), v = static_cast<float>(b), w = 1.0f - u - v;
      glm::vec3 normal(0.0f);
      if constexpr (kNormals) {
        normal = w * mesh_.normals[tri.x] + u * mesh_.normals[tri.y] + v * mesh_.normals[tri.z];
        // glm::normalize's arithmetic, its length tested once.
        const float length2 = glm::dot(normal, normal);
        normal = length2 > 0.0f ? normal * (1.0f / std::sqrt(length2)) : glm::normalize(glm::cross(p[1] - p[0], p[2] - p[0]));
      }
      element(next++, w * p[0] + u * p[1] + v * p[2], normal, element_area);
    };
    if (c == 1) {  // the triangle whole: (i + 1/3) / c without the divisions
      add(1.0 / 3.0, 1.0 / 3.0);
      return;
    }
    for (int i = 0; i < c; ++i)
      for (int j = 0; i + j < c; ++j) {
        add((i + 1.0 / 3.0) / c, (j + 1.0 / 3.0) / c);                        // upward
        if (i + j + 1 < c) add((i + 2.0 / 3.0) / c, (j + 2.0 / 3.0) / c);    // downward
      }
  }

 private:
  static double triangle_area(glm::vec3 p0, glm::vec3 p1, glm::vec3 p2) { return 0.5 * glm::length(glm::cross(p1 - p0, p2 - p0)); }
  const Mesh& mesh_;
  std::vector<int> cuts_;            // each triangle's n (0 for a degenerate one)
  std::vector<std::size_t> first_;   // each triangle's first element
};

// The nearest-sample searches stop where every sample left lies beyond a bound; the bound's square
// is shrunk by this factor, far more than the rounding of the coordinates and distances (about
// 1e-6 of a cell), so that a sample skipped cannot be the nearest.
constexpr float kReachMargin = 1.0f - 1e-4f;

// A uniform grid over the mesh's bounding box, with cells of about the samples' spacing. It stays
// the same while the samples move between Lloyd steps, so the area elements are bucketed once.
class CellGrid {
 public:
  CellGrid(const BoundingBox& box, float cell) : lo_(box.lo) {
    cell_ = std::max(cell, 1e-30f);
    dims_ = glm::clamp(glm::ivec3(glm::floor((box.hi - lo_) / cell_)) + 1, glm::ivec3(1), glm::ivec3(1024));
    const glm::vec3 per_cell = (box.hi - lo_) / glm::vec3(dims_);
    cell_ = std::max(cell_, std::max({per_cell.x, per_cell.y, per_cell.z}) * 1.0001f);
  }
  float cell() const { return cell_; }
  glm::ivec3 dims() const { return dims_; }
  std::size_t cells() const { return static_cast<std::size_t>(dims_.x) * dims_.y * dims_.z; }
  glm::ivec3 coordinates(glm::vec3 p) const { return glm::clamp(glm::ivec3(glm::floor((p - lo_) / cell_)), glm::ivec3(0), dims_ - 1); }
  std::size_t index(glm::ivec3 c) const { return (static_cast<std::size_t>(c.z) * dims_.y + c.y) * dims_.x + c.x; }
  // How far p lies inside its cell: the distance to the cell's nearest face (0 where rounding puts
  // it on or past one). A sample two cells away along an axis is at least cell() + inset(p) from p.
  float inset(glm::vec3 p) const {
    const glm::vec3 low = corner(coordinates(p));
    const glm::vec3 inside = glm::min(p - low, low + cell_ - p);
    return std::max(std::min({inside.x, inside.y, inside.z}), 0.0f);
  }
  glm::vec3 corner(glm::ivec3 c) const { return lo_ + glm::vec3(c) * cell_; }  // the cell's lowest corner
  glm::ivec3 cell_of(std::size_t i) const {
    return {static_cast<int>(i % dims_.x), static_cast<int>(i / dims_.x % dims_.y), static_cast<int>(i / dims_.x / dims_.y)};
  }
  // Counting sort of `points` by cell: `start` gets cells() + 1 run starts, `order` the indices.
  // The points' cells are found on the worker threads, the counts and the order in one pass.
  void bucket(const std::vector<glm::vec3>& points, std::vector<int>& start, std::vector<int>& order) const {
    start.assign(cells() + 1, 0);
    std::vector<int> cell_of_point(points.size());
    parallel_for(points.size(), 16384, [&](std::size_t begin, std::size_t end) {
      for (std::size_t i = begin; i < end; ++i) cell_of_point[i] = static_cast<int>(index(coordinates(points[i])));
    });
    for (int cell : cell_of_point) ++start[cell + 1];
    for (std::size_t i = 1; i < start.size(); ++i) start[i] += start[i - 1];
    order.resize(points.size());
    std::vector<int> fill(start.begin(), start.end() - 1);
    for (std::size_t i = 0; i < points.size(); ++i) order[fill[cell_of_point[i]]++] = static_cast<int>(i);
  }

 private:
  glm::vec3 lo_;
  float cell_;
  glm::ivec3 dims_;
};

// Positions and normals as separate arrays, so that one cell's elements are compared with its
// candidate samples by vector instructions.
struct PointArrays {
  std::vector<float> x, y, z, nx, ny, nz;
  void resize(std::size_t n) {
    for (std::vector<float>* v : {&x, &y, &z, &nx, &ny, &nz}) v->resize(n);
  }
  void set(std::size_t i, glm::vec3 p, glm::vec3 n) {
    x[i] = p.x, y[i] = p.y, z[i] = p.z;
    nx[i] = n.x, ny[i] = n.y, nz[i] = n.z;
  }
  glm::vec3 position(std::size_t i) const { return {x[i], y[i], z[i]}; }
  glm::vec3 normal(std::size_t i) const { return {nx[i], ny[i], nz[i]}; }
};

// The area elements in cell order (in the order they were made within a cell), each occupied
// cell's run padded to whole vectors of kLanes: a padding slot lies beyond every sample (its
// distance overflows to infinity) and has no area. Every later step indexes the elements by their
// slot here, so that nearest_samples stores a vector's samples in one instruction and the sums
// over an area read one copy of the elements. With each occupied cell, its neighbourhood: the
// cell and its 26 neighbours that lie in the grid, as up to 9 rows along x of up to 3 cells (each
// row one run of the grid's cells, and so of the samples bucketed by cell), in z, y order. The
// grid stays while the samples move, so every pass of nearest_samples reuses them.
struct ElementCells {
  static constexpr int kLanes = static_cast<int>(xsimd::batch<float>::size);
  ElementCells(const Subdivision& subdivision, const CellGrid& grid) {
    // Each element's cell, then the occupied cells' runs and each element's slot in them: a
    // counting sort, which keeps the elements' order within a cell.
    std::vector<int> cell_of(subdivision.elements());
    parallel_for(subdivision.triangles(), 1024, [&](std::size_t begin, std::size_t end) {
      for (std::size_t t = begin; t < end; ++t)
        subdivision.for_each_element<false>(t, [&](std::size_t e, glm::vec3 p, glm::vec3, double) {
          cell_of[e] = static_cast<int>(grid.index(grid.coordinates(p)));
        });
    });
    std::vector<int> next_slot(grid.cells(), 0);  // first each cell's count, then its next slot
    for (int c : cell_of) ++next_slot[c];
    int padded_size = 0;
    for (std::size_t c = 0; c < next_slot.size(); ++c) {
      const int count = next_slot[c];
      if (count == 0) continue;
      occupied.push_back({static_cast<int>(c), padded_size, count});
      next_slot[c] = padded_size;
      padded_size += (count + kLanes - 1) / kLanes * kLanes;
    }
    slot_of.resize(cell_of.size());
    for (std::size_t e = 0; e < cell_of.size(); ++e) slot_of[e] = next_slot[cell_of[e]]++;
    points.resize(padded_size);
    std::fill(points.x.begin(), points.x.end(), std::numeric_limits<float>::max());
    areas.assign(padded_size, 0.0);
    parallel_for(subdivision.triangles(), 1024, [&](std::size_t begin, std::size_t end) {
      for (std::size_t t = begin; t < end; ++t)
        subdivision.for_each_element<true>(t, [&](std::size_t e, glm::vec3 p, glm::vec3 n, double area) {
          points.set(slot_of[e], p, n);
          areas[slot_of[e]] = area;
        });
    });
    row_start.push_back(0);
    for (const Cell& cell : occupied) {
      const glm::ivec3 centre = grid.cell_of(static_cast<std::size_t>(cell.cell));
      const int x_lo = std::max(centre.x - 1, 0), x_hi = std::min(centre.x + 1, grid.dims().x - 1);
      for (int z = std::max(centre.z - 1, 0); z <= std::min(centre.z + 1, grid.dims().z - 1); ++z)
        for (int y = std::max(centre.y - 1, 0); y <= std::min(centre.y + 1, grid.dims().y - 1); ++y)
          rows.push_back({static_cast<int>(grid.index({x_lo, y, z})), static_cast<int>(grid.index({x_hi, y, z})) + 1});
      row_start.push_back(static_cast<int>(rows.size()));
    }
  }
  struct Cell {
    int cell, first, count;  // the grid's cell, its run's start and its element count (unpadded)
  };
  struct Row {
    int first, end;  // the grid's cells [first, end)
  };
  std::span<const Row> neighbourhood(std::size_t o) const {
    return {rows.data() + row_start[o], static_cast<std::size_t>(row_start[o + 1] - row_start[o])};
  }
  std::size_t slots() const { return areas.size(); }
  std::vector<Cell> occupied;
  PointArrays points;
  std::vector<double> areas;
  std::vector<int> slot_of;  // each element's slot, in the order the elements were made
  std::vector<Row> rows;
  std::vector<int> row_start;
};

// A sample as the nearest-sample searches read it, in 32 bytes: copying one into a cell's
// neighbourhood is one vector load and store (seven arrays cost a third of the searches' time).
struct alignas(32) SampleRecord {
  float x, y, z, nx, ny, nz;
  int32_t sample, unused;
};

// The samples in the grid's cells, for nearest-sample queries, in cell order, so that a row of
// cells' samples is one run of memory, each broadcast from there to a vector of elements.
class SampleCells {
 public:
  SampleCells(const CellGrid& grid, const std::vector<glm::vec3>& positions, const std::vector<glm::vec3>& normals)
      : grid_(grid) {
    std::vector<int> members;
    grid.bucket(positions, start_, members);
    records_.resize(members.size());
    for (std::size_t k = 0; k < members.size(); ++k) {
      const glm::vec3 p = positions[members[k]], n = normals[members[k]];
      records_[k] = {p.x, p.y, p.z, n.x, n.y, n.z, members[k], 0};
    }
  }

  // The run of records() that holds the samples of grid cells [first, end).
  int run_begin(int first) const { return start_[first]; }
  int run_end(int end) const { return start_[end]; }
  const std::vector<SampleRecord>& records() const { return records_; }

  // The nearest sample for which accept(sample) holds, or -1: rings of cells outwards until no
  // closer one can remain. From ring `first_ring` on, with `found` at squared distance `best`
  // the nearest accepted in the rings before it.
  template <class Accept>
  int nearest(glm::vec3 x, const Accept& accept, int first_ring = 0, float best = std::numeric_limits<float>::max(),
              int found = -1) const {
    const glm::ivec3 centre = grid_.coordinates(x), dims = grid_.dims();
    const float cell = grid_.cell();
    const float inset = grid_.inset(x);
    const int rings = std::max({dims.x, dims.y, dims.z});
    for (int ring = first_ring; ring <= rings; ++ring) {
      // Every sample in ring r >= 1 is at least (r - 1) cells and x's inset away; the bound is
      // shrunk by far more than the rounding of the distances, so a sample it skips cannot win.
      const float reach = ring == 0 ? 0.0f : (ring - 1) * cell + inset;
      if (found >= 0 && reach * reach * kReachMargin > best) break;
      // The samples of the cells from x_lo to x_hi of one row: one run of the arrays.
      auto visit = [&](int x_lo, int x_hi, int y, int z) {
        const int end = start_[grid_.index({x_hi, y, z}) + 1];
        for (int k = start_[grid_.index({x_lo, y, z})]; k < end; ++k) {
          const glm::vec3 d = glm::vec3(records_[k].x, records_[k].y, records_[k].z) - x;
          const float d2 = glm::dot(d, d);
          if (d2 < best && accept(records_[k].sample)) best = d2, found = records_[k].sample;
        }
      };
      // The cells of the ring's shell that lie in the grid, in z, y, x order: a whole row where
      // the row lies on a face of the shell, its two ends otherwise.
      const glm::ivec3 lo = glm::max(centre - ring, glm::ivec3(0)), hi = glm::min(centre + ring, dims - 1);
      for (int z = lo.z; z <= hi.z; ++z)
        for (int y = lo.y; y <= hi.y; ++y) {
          if (std::abs(z - centre.z) == ring || std::abs(y - centre.y) == ring) {
            visit(lo.x, hi.x, y, z);
          } else {
            if (centre.x - ring >= 0) visit(centre.x - ring, centre.x - ring, y, z);
            if (ring > 0 && centre.x + ring < dims.x) visit(centre.x + ring, centre.x + ring, y, z);
          }
        }
    }
    return found;
  }

 private:
  const CellGrid& grid_;
  std::vector<int> start_;
  std::vector<SampleRecord> records_;
};

// Each element's sample: the nearest whose normal is within a cone of the element's (cos above
// `min_cosine`), or the nearest one at all. A cell's elements are compared with the samples of its
// neighbourhood together; an element whose nearest agreeing sample there is farther than a cell's
// width and its inset (about 1 in 450 on the bunny) searches the rings of cells beyond it.
// The neighbourhood's samples are copied once per cell into one run of records (on the bunny a
// neighbourhood is 9 rows of about 11 samples in all, and a cell has about 4 vectors of elements:
// walking the rows for each vector cost more than the distances).
// `owner` gets each slot's sample (-1 for a padding slot); it keeps its memory from one pass to
// the next.
void nearest_samples(const ElementCells& element_cells, const CellGrid& grid, const std::vector<glm::vec3>& positions,
                     const std::vector<glm::vec3>& normals, float min_cosine, std::vector<int>& owner) {
  owner.resize(element_cells.slots());
  const SampleCells samples(grid, positions, normals);
  using Floats = xsimd::batch<float>;
  using Ints = xsimd::batch<int32_t>;
  const Floats cell_width(grid.cell());
  alignas(64) std::array<float, ElementCells::kLanes> lane_numbers;
  for (int i = 0; i < ElementCells::kLanes; ++i) lane_numbers[i] = static_cast<float>(i);
  const Floats lane = Floats::load_aligned(lane_numbers.data());
  parallel_for(element_cells.occupied.size(), 16, [&](std::size_t begin, std::size_t end) {
    std::vector<SampleRecord> near;  // the neighbourhood's samples, in its order
    for (std::size_t o = begin; o < end; ++o) {
      const ElementCells::Cell& cell = element_cells.occupied[o];
      std::size_t count = 0;
      for (const ElementCells::Row row : element_cells.neighbourhood(o))
        count += static_cast<std::size_t>(samples.run_end(row.end) - samples.run_begin(row.first));
      if (near.size() < count) near.resize(count);
      SampleRecord* next = near.data();
      for (const ElementCells::Row row : element_cells.neighbourhood(o))
        for (int k = samples.run_begin(row.first); k < samples.run_end(row.end); ++k) *next++ = samples.records()[k];
      const glm::vec3 corner = grid.corner(grid.cell_of(static_cast<std::size_t>(cell.cell)));
      for (int first = cell.first; first < cell.first + cell.count; first += ElementCells::kLanes) {
        // kLanes elements against every sample of the neighbourhood, in its order.
        const PointArrays& e = element_cells.points;
        const Floats ex = Floats::load_unaligned(&e.x[first]), ey = Floats::load_unaligned(&e.y[first]),
                     ez = Floats::load_unaligned(&e.z[first]);
        const Floats enx = Floats::load_unaligned(&e.nx[first]), eny = Floats::load_unaligned(&e.ny[first]),
                     enz = Floats::load_unaligned(&e.nz[first]);
        Floats best(std::numeric_limits<float>::max());
        Floats found = xsimd::bitwise_cast<Floats>(Ints(-1));
        for (const SampleRecord& r : std::span<const SampleRecord>(near.data(), count)) {
          // The same sums as glm::dot in the ring search, so both give the same nearest sample.
          const Floats dx = r.x - ex, dy = r.y - ey, dz = r.z - ez;
          const Floats d2 = dx * dx + dy * dy + dz * dz;
          const auto closer = (d2 < best) & (r.nx * enx + r.ny * eny + r.nz * enz > min_cosine);
          best = xsimd::select(closer, d2, best);
          found = xsimd::select(closer, Floats(std::bit_cast<float>(r.sample)), found);
        }
        // Samples outside the neighbourhood lie at least a cell and the element's inset away
        // (CellGrid::inset, for the elements of one cell).
        auto inside = [&](const Floats& p, float lo) { return xsimd::min(p - lo, (lo + grid.cell()) - p); };
        const Floats inset = xsimd::max(
            xsimd::min(xsimd::min(inside(ex, corner.x), inside(ey, corner.y)), inside(ez, corner.z)), Floats(0.0f));
        const Floats reach = cell_width + inset;
        const auto settled = best < reach * reach * kReachMargin;
        xsimd::bitwise_cast<Ints>(xsimd::select(settled, found, xsimd::bitwise_cast<Floats>(Ints(-1)))).store_unaligned(&owner[first]);
        const int elements_here = cell.first + cell.count - first;
        if (!xsimd::any(!settled && lane < Floats(static_cast<float>(elements_here)))) continue;
        // The rest by the ring search, from the ring past the neighbourhood with its nearest.
        alignas(64) std::array<float, ElementCells::kLanes> best_here;
        alignas(64) std::array<int32_t, ElementCells::kLanes> found_here;
        best.store_aligned(best_here.data());
        xsimd::bitwise_cast<Ints>(found).store_aligned(found_here.data());
        for (int i = 0; i < std::min(ElementCells::kLanes, elements_here); ++i) {
          if (owner[first + i] >= 0) continue;
          const glm::vec3 x = e.position(first + i), normal = e.normal(first + i);
          const int agreeing = samples.nearest(
              x, [&](int sample) { return glm::dot(normals[sample], normal) > min_cosine; }, 2, best_here[i], found_here[i]);
          owner[first + i] = agreeing >= 0 ? agreeing : samples.nearest(x, [](int) { return true; });
        }
      }
    }
  });
}

// The cones of nearest_samples. A picked vertex's own normal carries the bumps of a scanned
// surface, so the first assignment only keeps thin walls apart (90 degrees); once each sample has
// its area's mean normal, an element joins a sample within 37 degrees of it, so that a sample's
// area stays on one side of a crease or a fold too, where the sampler lights all of it through
// one normal. Measured on the bunny at 512x512 (p99 of the SSS term): 6.26 % with 90 degrees
// throughout; 5.96 % at 60 degrees, 5.75 % at 45, 5.55 % at 37, 5.64 % at 30.
constexpr float kThinWallCosine = 0.0f;
constexpr float kSameSideCosine = 0.8f;  // 37 degrees

// Each sample's elements (their slots), in the order the elements were made, which follows the
// mesh's faces (a counting sort by owner), for the coverage points' k-means, which takes each
// sample's elements together and seeds itself from elements spread through that order (spread
// through the cells' order instead, one step's seeds left the bunny's three-light rel. RMSE 0.09
// points worse).
struct Membership {
  Membership(const ElementCells& elements, const std::vector<int>& owner, std::size_t samples) : start(samples + 1, 0) {
    for (int slot : elements.slot_of) ++start[owner[slot] + 1];
    for (std::size_t s = 1; s < start.size(); ++s) start[s] += start[s - 1];
    element.resize(elements.slot_of.size());
    std::vector<int> fill(start.begin(), start.end() - 1);
    for (int slot : elements.slot_of) element[fill[owner[slot]]++] = slot;
  }
  std::size_t samples() const { return start.size() - 1; }
  std::span<const int> of(std::size_t sample) const {
    return {element.data() + start[sample], static_cast<std::size_t>(start[sample + 1] - start[sample])};
  }
  std::vector<int> start, element;
};

// Calls body(element, sample) for every element whose owner is a sample from `first`, each
// sample's elements in element order and on one thread: the workers split the samples into runs
// and each walks all the elements for those of its run. A sum over a sample's area then adds the
// same terms in the same order whatever the threads, reading the elements' arrays in order (a
// counting sort by owner before each sum, and the sums' gathers, cost 1 to 1.5 ms more a build).
template <class Body>
void for_each_owned_element(const std::vector<int>& owner, std::size_t first, std::size_t samples, const Body& body) {
  if (first >= samples) return;
  const std::size_t runs = std::min<std::size_t>(static_cast<std::size_t>(worker_count()), samples - first);
  parallel_for(runs, 1, [&](std::size_t begin, std::size_t end) {
    const int lo = static_cast<int>(first + begin * (samples - first) / runs);
    const int hi = static_cast<int>(first + end * (samples - first) / runs);
    const int* const owners = owner.data();
    const std::size_t slots = owner.size();
    const Body local = body;  // its captures in registers: through the reference they were reloaded after every store
    for (std::size_t e = 0; e < slots; ++e)
      if (owners[e] >= lo && owners[e] < hi) local(static_cast<int>(e), owners[e]);
  });
}

// A movable sample's normal becomes the mean direction of its area's normals: the sampler lights
// the whole area through it, and one point's normal on a scanned surface carries the bumps of its
// triangles (on the bunny at STL 2048 the per-pixel p99 fell from 10.7 % to 9.3 %, the median from
// 1.09 % to 0.99 %; the mean normal's shorter length, kept, made both worse: docs/accuracy.md).
// With `centroids`, each movable sample's area centroid too (for Lloyd's step), from the same
// walk over its elements; with `areas` instead, every sample's area (the walk then takes the
// samples that stay too).
void take_mean_normals(const ElementCells& elements, const std::vector<int>& owner, std::size_t first_movable,
                       std::vector<glm::vec3>& normals, std::vector<glm::vec3>* centroids, std::vector<double>* areas) {
  const std::size_t samples = normals.size();
  struct Sums {
    glm::dvec3 vector_area{0.0}, weighted{0.0};
    double area = 0.0;
  };
  std::vector<Sums> sums(samples);
  // The arrays' data as pointers, so that the loop keeps them in registers (through the vectors it
  // reloaded them after every store to a sum).
  Sums* const sum = sums.data();
  const double* const area = elements.areas.data();
  const PointArrays& p = elements.points;
  const float *const x = p.x.data(), *const y = p.y.data(), *const z = p.z.data();
  const float *const nx = p.nx.data(), *const ny = p.ny.data(), *const nz = p.nz.data();
  // One walk for each set of sums, so that a walk adds only the ones it is asked for.
  auto walk = [&]<bool kWeighted, bool kArea>(std::size_t first) {
    for_each_owned_element(owner, first, samples, [=](int e, int s) {
      sum[s].vector_area += area[e] * glm::dvec3(nx[e], ny[e], nz[e]);
      if constexpr (kWeighted) sum[s].weighted += area[e] * glm::dvec3(x[e], y[e], z[e]);
      if constexpr (kArea) sum[s].area += area[e];
    });
  };
  if (centroids) walk.template operator()<true, true>(first_movable);
  else if (areas) walk.template operator()<false, true>(0);
  else walk.template operator()<false, false>(first_movable);
  if (centroids) centroids->resize(samples);
  if (areas) {
    areas->resize(samples);
    for (std::size_t s = 0; s < samples; ++s) (*areas)[s] = sums[s].area;
  }
  for (std::size_t s = first_movable; s < samples; ++s) {
    if (glm::length(sums[s].vector_area) > 0.0) normals[s] = glm::vec3(glm::normalize(sums[s].vector_area));
    if (centroids) (*centroids)[s] = glm::vec3(sums[s].weighted / sums[s].area);  // NaN for no area: such a sample stays
  }
}

// Each sample's own point for its coverage: the paper's single ray (also a vertex's, whose
// one-third area is the mesh's finest).
void take_own_coverage_points(SampleSet& set) {
  set.coverage_positions = set.positions;
  set.coverage_normals = set.normals;
  set.coverage_offsets.resize(set.positions.size() + 1);
  for (std::size_t i = 0; i < set.coverage_offsets.size(); ++i) set.coverage_offsets[i] = static_cast<int>(i);
}

// `count` of a sample's elements that split its area into parts of about equal size: k-means
// (Lloyd's algorithm over the elements, seeded by elements spread through their order, which
// follows the mesh's faces), each part represented by its element nearest to its centroid. One
// step: against the converged reference the bunny's SSS term is the same within 0.02 points of
// rel. RMSE and 0.1 of p99 after 0 to 4 steps (8 parts of about 35 elements; docs/accuracy.md),
// and each step takes about 0.18 ms of the bunny's STL build (1.6 ms at 4 steps, 1.1 at one).
// The elements' coordinates as separate arrays, so that each centre is compared with all of them
// by vector instructions (in centre order, the first nearest winning, as a loop over the centres).
// Its arrays live in `scratch`, which one worker reuses from sample to sample.
struct KMeansScratch {
  std::vector<float> x, y, z, nearest_distance2;
  std::vector<int32_t> nearest;
  std::vector<glm::vec3> centres;
  std::vector<glm::dvec3> sum;
  std::vector<double> weight;
  std::vector<float> closest;
};
std::vector<int> spread_elements(const ElementCells& elements, std::span<const int> members, std::size_t count,
                                 KMeansScratch& scratch) {
  using Floats = xsimd::batch<float>;
  constexpr int kSteps = 1;
  constexpr std::size_t kLanes = Floats::size;
  const std::size_t n = members.size(), padded = (n + kLanes - 1) / kLanes * kLanes;
  // Padding lanes lie beyond every centre (their distance overflows to infinity), so they keep
  // label 0 and are never read back.
  std::vector<float> &x = scratch.x, &y = scratch.y, &z = scratch.z, &nearest_distance2 = scratch.nearest_distance2;
  x.assign(padded, std::numeric_limits<float>::max()), y.assign(padded, 0.0f), z.assign(padded, 0.0f);
  nearest_distance2.resize(padded);
  std::vector<int32_t>& nearest = scratch.nearest;
  nearest.resize(padded);
  for (std::size_t i = 0; i < n; ++i) {
    x[i] = elements.points.x[members[i]], y[i] = elements.points.y[members[i]], z[i] = elements.points.z[members[i]];
  }
  std::vector<glm::vec3>& centres = scratch.centres;
  centres.clear();
  for (std::size_t j = 0; j < count; ++j) centres.push_back(elements.points.position(members[(2 * j + 1) * n / (2 * count)]));
  auto assign_to_centres = [&] {
    for (std::size_t i = 0; i < padded; i += kLanes) {
      const Floats px = Floats::load_unaligned(&x[i]), py = Floats::load_unaligned(&y[i]), pz = Floats::load_unaligned(&z[i]);
      Floats best(std::numeric_limits<float>::max());
      Floats label(0.0f);  // the centre's index, exact in a float
      for (std::size_t c = 0; c < count; ++c) {
        const Floats dx = px - centres[c].x, dy = py - centres[c].y, dz = pz - centres[c].z;
        const Floats distance2 = dx * dx + dy * dy + dz * dz;  // glm::dot's sums, in its order
        const auto closer = distance2 < best;
        best = xsimd::select(closer, distance2, best);
        label = xsimd::select(closer, Floats(static_cast<float>(c)), label);
      }
      best.store_unaligned(&nearest_distance2[i]);
      xsimd::batch_cast<int32_t>(label).store_unaligned(&nearest[i]);
    }
  };
  for (int step = 0; step < kSteps; ++step) {
    assign_to_centres();
    std::vector<glm::dvec3>& sum = scratch.sum;
    std::vector<double>& weight = scratch.weight;
    sum.assign(count, glm::dvec3(0.0));
    weight.assign(count, 0.0);
    for (std::size_t i = 0; i < n; ++i) {
      const int e = members[i];
      sum[nearest[i]] += elements.areas[e] * glm::dvec3(elements.points.position(e));
      weight[nearest[i]] += elements.areas[e];
    }
    for (std::size_t c = 0; c < count; ++c)
      if (weight[c] > 0.0) centres[c] = glm::vec3(sum[c] / weight[c]);
  }
  assign_to_centres();
  std::vector<int> picked(count, members.front());
  std::vector<float>& closest = scratch.closest;
  closest.assign(count, std::numeric_limits<float>::max());
  for (std::size_t i = 0; i < n; ++i)
    if (nearest_distance2[i] < closest[nearest[i]]) closest[nearest[i]] = nearest_distance2[i], picked[nearest[i]] = members[i];
  return picked;
}

// Of each sample's elements, `per_sample` spread over its area, or all of them where there are
// fewer.
void take_coverage_points(const ElementCells& elements, const Membership& members, int per_sample, SampleSet& set) {
  const std::size_t n = set.positions.size();
  std::vector<std::vector<int>> picked(n);
  parallel_for(n, 256, [&](std::size_t begin, std::size_t end) {
    KMeansScratch scratch;
    for (std::size_t s = begin; s < end; ++s) {
      const std::span<const int> own = members.of(s);
      const std::size_t count = std::min<std::size_t>(own.size(), static_cast<std::size_t>(per_sample));
      picked[s] = count < own.size() ? spread_elements(elements, own, count, scratch) : std::vector<int>(own.begin(), own.end());
    }
  });
  set.coverage_offsets.assign(1, 0);
  for (std::size_t s = 0; s < n; ++s) {
    for (int e : picked[s]) {
      set.coverage_positions.push_back(elements.points.position(e));
      set.coverage_normals.push_back(elements.points.normal(e));
    }
    if (picked[s].empty()) {  // an area too small for an element of its own: the sample's own point
      set.coverage_positions.push_back(set.positions[s]);
      set.coverage_normals.push_back(set.normals[s]);
    }
    set.coverage_offsets.push_back(static_cast<int>(set.coverage_positions.size()));
  }
}

// The areas of a set of samples of the mesh: dense subdivided elements, each to its nearest
// sample. Each of `relaxation_steps` first moves every sample to the element of its cell nearest to
// the cell's centroid (Lloyd's relaxation, on the surface) and measures the cells again: a sample
// off the centre of the area it stands for puts that area's light off by as much, which shows as
// a blotch wherever the picked vertices are irregular (one per grid cell, anywhere in it). Only
// the samples from `first_movable` on move, and they take their area's mean normal direction.
// Fills set.areas and, from the same elements, the coverage points.
void sample_areas(const Mesh& mesh, SampleSet& set, int relaxation_steps, int coverage_rays, std::size_t first_movable) {
  std::vector<glm::vec3>& positions = set.positions;
  std::vector<glm::vec3>& normals = set.normals;
  // 32 elements a sample (the bunny at STL 2048: 35, its triangles mostly whole): against the
  // converged reference the SSS term's error at 32, 48 and 64 a sample differs by no more than the
  // elements' layout moves it (rel. RMSE within 0.05 points, p99 within 0.3), and the STL build
  // takes a fifth to a third less time than at 64 (docs/accuracy.md, "Fewer elements").
  constexpr int kElementsPerSample = 32;
  const double surface = set.surface_area;
  const double spacing = std::sqrt(surface / std::max<std::size_t>(positions.size(), 1));
  const CellGrid grid(bounding_box(mesh.positions), static_cast<float>(spacing));
  const ElementCells elements(Subdivision(mesh, surface, positions.size(), kElementsPerSample), grid);
  std::vector<int> owner;
  std::vector<glm::vec3> centroids;
  // Each element to its nearest sample within the cone, then the movable samples' mean normals
  // (and, while Lloyd's steps remain, their areas' centroids; after the last, the areas).
  enum class Then { Normals, Centroids, Areas };
  auto measure_areas = [&](float min_cosine, Then then) {
    nearest_samples(elements, grid, positions, normals, min_cosine, owner);
    take_mean_normals(elements, owner, first_movable, normals, then == Then::Centroids ? &centroids : nullptr,
                      then == Then::Areas ? &set.areas : nullptr);
  };
  measure_areas(kThinWallCosine, Then::Normals);
  measure_areas(kSameSideCosine, relaxation_steps > 0 ? Then::Centroids : Then::Areas);
  std::vector<float> closest;
  for (int step = 0; step < relaxation_steps; ++step) {
    // Each movable sample to its element nearest its area's centroid (of those as near, the first
    // in the elements' order).
    closest.assign(positions.size(), std::numeric_limits<float>::max());
    float* const closest_distance2 = closest.data();
    glm::vec3* const position = positions.data();
    const glm::vec3* const centroid = centroids.data();
    const float *const x = elements.points.x.data(), *const y = elements.points.y.data(), *const z = elements.points.z.data();
    for_each_owned_element(owner, first_movable, positions.size(), [=](int e, int s) {
      const glm::vec3 d = glm::vec3(x[e], y[e], z[e]) - centroid[s];
      if (glm::dot(d, d) < closest_distance2[s]) closest_distance2[s] = glm::dot(d, d), position[s] = glm::vec3(x[e], y[e], z[e]);
    });
    measure_areas(kSameSideCosine, step + 1 < relaxation_steps ? Then::Centroids : Then::Areas);
  }
  if (coverage_rays == 1) take_own_coverage_points(set);
  else take_coverage_points(elements, Membership(elements, owner, positions.size()), coverage_rays, set);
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

Grid make_grid(const BoundingBox& box, int cells) {
  const glm::vec3 extent = glm::max(box.hi - box.lo, glm::vec3(1e-30f));
  return {box.lo, extent / static_cast<float>(cells), cells};
}

// The largest N (cells per axis) whose occupied cells fit in `capacity`. The vertices' offsets
// from the box's corner are computed once (the same floats Grid::index computes from them), as
// separate arrays so that the cells of a vector of them come from vector instructions (the same
// division, floor and clamp as Grid::index); the counts for a few N at a time run on the worker
// threads. The counts do not grow with N at every step, so the search goes on upwards until an N
// occupies more than twice the capacity.
int largest_fitting_grid(const Mesh& mesh, int capacity) {
  using Floats = xsimd::batch<float>;
  using Ints = xsimd::batch<int32_t>;
  constexpr std::size_t kLanes = Floats::size;
  const BoundingBox box = bounding_box(mesh.positions);
  const std::size_t n = mesh.positions.size(), padded = (n + kLanes - 1) / kLanes * kLanes;
  // Padding lanes repeat the first vertex, which is counted anyway.
  std::vector<float> x(padded), y(padded), z(padded);
  for (std::size_t i = 0; i < padded; ++i) {
    const glm::vec3 d = mesh.positions[i < n ? i : 0] - box.lo;
    x[i] = d.x, y[i] = d.y, z[i] = d.z;
  }
  auto occupied_cells = [&](int cells) {
    const glm::vec3 cell = make_grid(box, cells).cell;
    // A byte a cell, each vertex's stored without reading it (a set bit was a read, a shift and
    // a write, each vertex's waiting on the one before it in the same word), counted at the end:
    // a test before each store was a branch the predictor missed half the time.
    const std::size_t cell_count = static_cast<std::size_t>(cells) * cells * cells;
    std::vector<uint8_t> occupied((cell_count + 7) / 8 * 8, 0);
    const Ints last(cells - 1), zero(0), row(cells);
    auto axis = [&](const std::vector<float>& d, std::size_t i, float size) {
      return xsimd::min(xsimd::max(xsimd::batch_cast<int32_t>(xsimd::floor(Floats::load_unaligned(&d[i]) / Floats(size))), zero), last);
    };
    alignas(64) int32_t index[kLanes];
    for (std::size_t i = 0; i < padded; i += kLanes) {
      ((axis(z, i, cell.z) * row + axis(y, i, cell.y)) * row + axis(x, i, cell.x)).store_aligned(index);
      for (const int32_t c : index) occupied[c] = 1;
    }
    int count = 0;
    for (std::size_t c = 0; c < occupied.size(); c += 8) {
      uint64_t word;  // eight cells' bytes, each 0 or 1
      std::memcpy(&word, &occupied[c], sizeof word);
      count += std::popcount(word);
    }
    return count;
  };
  // No more than N^3 cells can be occupied: an N with N^3 <= capacity fits without counting, and
  // one with N^3 <= 2 capacity cannot end the search, so those are counted only if no larger N
  // fits (the bunny at 2048: N 13 to 16 never counted).
  constexpr int kLargest = 512, kBatch = 4;
  auto cube = [](long long n) { return n * n * n; };
  int fits_uncounted = 1;
  while (fits_uncounted < kLargest && cube(fits_uncounted + 1) <= capacity) ++fits_uncounted;
  int cannot_stop = fits_uncounted;
  while (cannot_stop < kLargest && cube(cannot_stop + 1) <= 2LL * capacity) ++cannot_stop;
  int best = 0;
  bool stopped = false;
  for (int from = cannot_stop + 1; from <= kLargest && !stopped; from += kBatch) {
    std::array<int, kBatch> counts{};
    parallel_for(kBatch, 1, [&](std::size_t begin, std::size_t end) {
      for (std::size_t k = begin; k < end; ++k)
        if (from + static_cast<int>(k) <= kLargest) counts[k] = occupied_cells(from + static_cast<int>(k));
    });
    for (int k = 0; k < kBatch && from + k <= kLargest && !stopped; ++k) {
      if (counts[k] <= capacity) best = from + k;
      stopped = counts[k] > 2 * capacity;
    }
  }
  for (int n = cannot_stop; best == 0 && n > fits_uncounted; --n)
    if (occupied_cells(n) <= capacity) best = n;
  return best > 0 ? best : fits_uncounted;
}

int normal_k(int bins) {
  const int k = static_cast<int>(std::lround(std::sqrt(bins / 2.0)));
  if (k < 1 || 2 * k * k != bins)
    throw InputError("normal_bins must be 2 k^2 (2, 8, 18, 32, ...), got " + std::to_string(bins));
  return k;
}

// Round-robin over the groups in the order of their keys, a seeded random order inside each
// group (the groups shuffled in that order, each from its members in vertex order).
std::vector<int> pick_from_groups(const std::vector<long long>& group_of, int capacity, uint64_t seed, int& groups_out) {
  std::vector<int> by_group(group_of.size());
  for (std::size_t v = 0; v < by_group.size(); ++v) by_group[v] = static_cast<int>(v);
  // In the order of the keys (never negative), each key's members in vertex order: a radix sort
  // from the lowest digit, each pass a stable counting sort, with as few passes of at most 16 bits
  // as the largest key needs (one for the grid's cells: two passes of 11 bits took 0.35 ms of the
  // bunny's STL, its second reading the keys out of order).
  const long long largest = group_of.empty() ? 0 : *std::max_element(group_of.begin(), group_of.end());
  const int key_bits = std::max(1, static_cast<int>(std::bit_width(static_cast<unsigned long long>(largest))));
  const int passes = (key_bits + 15) / 16, digit_bits = (key_bits + passes - 1) / passes;
  std::vector<int> sorted(by_group.size()), start((std::size_t{1} << digit_bits) + 1);
  for (int shift = 0; shift < passes * digit_bits; shift += digit_bits) {
    std::fill(start.begin(), start.end(), 0);
    auto digit = [&](int v) { return static_cast<int>((group_of[v] >> shift) & ((1 << digit_bits) - 1)); };
    for (int v : by_group) ++start[digit(v) + 1];
    for (std::size_t d = 1; d < start.size(); ++d) start[d] += start[d - 1];
    for (int v : by_group) sorted[start[digit(v)]++] = v;
    by_group.swap(sorted);
  }
  std::vector<std::span<int>> groups;
  for (std::size_t first = 0, last = 0; first < by_group.size(); first = last) {
    while (last < by_group.size() && group_of[by_group[last]] == group_of[by_group[first]]) ++last;
    groups.emplace_back(by_group.data() + first, last - first);
  }
  groups_out = static_cast<int>(groups.size());
  std::mt19937_64 rng(seed);
  for (std::span<int> members : groups) std::shuffle(members.begin(), members.end(), rng);
  std::vector<int> picked;
  for (std::size_t round = 0; static_cast<int>(picked.size()) < capacity; ++round) {
    bool any = false;
    for (std::span<int> members : groups) {
      if (round >= members.size()) continue;
      any = true;
      picked.push_back(members[round]);
      if (static_cast<int>(picked.size()) == capacity) break;
    }
    if (!any) break;
  }
  return picked;
}

// Every vertex, and virtual points up to `minimum_points`.
PickedSamples pick_all_vertices(const Mesh& mesh, int minimum_points, uint64_t seed) {
  PickedSamples picked;
  SampleSet& set = picked.set;
  set.strategy = "all";
  set.surface_area = surface_area(mesh);
  set.positions = mesh.positions;
  set.normals = mesh.normals;
  const int missing = minimum_points - static_cast<int>(mesh.positions.size());
  if (missing <= 0) {
    picked.vertex_areas = true;
    return picked;
  }
  const AreaElements virtual_points = surface_points(mesh, missing, seed);
  set.positions.insert(set.positions.end(), virtual_points.positions.begin(), virtual_points.positions.end());
  set.normals.insert(set.normals.end(), virtual_points.normals.begin(), virtual_points.normals.end());
  set.virtual_points = static_cast<int>(virtual_points.positions.size());
  if (set.virtual_points > 0) set.strategy = "all+virtual";
  // The vertices' own one-thirds are lumps too coarse for a sparse mesh: the areas are measured
  // with a dense set of elements instead. The virtual points, placed at random, are relaxed into
  // the gaps between the vertices (which stay where they are).
  picked.first_movable = mesh.positions.size();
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

SampleSet all_vertices(const Mesh& mesh, int minimum_points, uint64_t seed, int relaxation_steps, int coverage_rays) {
  return measure_sample_areas(mesh, pick_all_vertices(mesh, minimum_points, seed), relaxation_steps, coverage_rays);
}

PickedSamples pick_samples(const Mesh& mesh, const AlgorithmParams& params) {
  const int capacity = params.stl_capacity;
  const int vertex_count = static_cast<int>(mesh.positions.size());
  if (vertex_count <= capacity) {
    // Virtual points only where they at least double the samples: a few dropped among the vertices
    // break their regular spacing and show as spots (docs/accuracy.md).
    const bool sparse = 2 * vertex_count <= capacity;
    return pick_all_vertices(mesh, params.virtual_points && sparse ? capacity : 0, params.seed);
  }
  PickedSamples result;
  SampleSet& set = result.set;
  // The surface's area summed by a worker while this thread picks (0.4 ms of the bunny's): the same
  // sum in the same order, as a background loop of one chunk.
  BackgroundLoop surface(1, 1, [&](std::size_t, std::size_t) { set.surface_area = surface_area(mesh); });
  SamplingStrategy strategy = params.strategy == SamplingStrategy::Auto ? SamplingStrategy::Grid : params.strategy;
  set.strategy = strategy_name(strategy);
  // The candidates: vertices on the surface. A vertex on no face (a zero normal; the Stanford
  // bunny has some) stands for no area, and a grid cell that picked it would have no sample of its
  // own: a hole in the STL that its neighbours cover unevenly.
  std::vector<int> candidates;
  for (int v = 0; v < vertex_count; ++v)
    if (glm::dot(mesh.normals[v], mesh.normals[v]) > 0.0f) candidates.push_back(v);
  const int count = static_cast<int>(candidates.size());
  std::vector<int> picked;
  if (count <= capacity) {
    picked = candidates;
  } else if (strategy == SamplingStrategy::Linear) {
    picked.assign(candidates.begin(), candidates.begin() + capacity);
  } else if (strategy == SamplingStrategy::Random) {
    std::mt19937_64 rng(params.seed);
    for (int i = 0; i < capacity; ++i)
      std::swap(candidates[i], candidates[i + std::uniform_int_distribution<int>(0, count - 1 - i)(rng)]);
    picked.assign(candidates.begin(), candidates.begin() + capacity);
  } else {
    std::vector<long long> group_of(count, 0);
    const bool by_position = strategy != SamplingStrategy::Normal;
    const bool by_normal = strategy != SamplingStrategy::Grid;
    const int k = by_normal ? normal_k(params.normal_bins) : 1;
    if (by_position) {
      set.grid_cells = params.grid_cells > 0 ? params.grid_cells : largest_fitting_grid(mesh, capacity);
      const Grid grid = make_grid(bounding_box(mesh.positions), set.grid_cells);
      for (int i = 0; i < count; ++i) group_of[i] = grid.index(mesh.positions[candidates[i]]);
    }
    if (by_normal)
      for (int i = 0; i < count; ++i) group_of[i] = group_of[i] * (2 * k * k) + normal_bin(mesh.normals[candidates[i]], k);
    for (int i : pick_from_groups(group_of, capacity, params.seed, set.groups)) picked.push_back(candidates[i]);
  }
  for (int v : picked) {
    set.positions.push_back(mesh.positions[v]);
    set.normals.push_back(mesh.normals[v]);
  }
  surface.finish();
  return result;
}

SampleSet measure_sample_areas(const Mesh& mesh, PickedSamples picked, int relaxation_steps, int coverage_rays) {
  SampleSet& set = picked.set;
  if (picked.vertex_areas) {
    set.areas = vertex_areas(mesh);
    take_own_coverage_points(set);
  } else {
    sample_areas(mesh, set, relaxation_steps, coverage_rays, picked.first_movable);
  }
  return std::move(set);
}

SampleSet build_sample_set(const Mesh& mesh, const AlgorithmParams& params) {
  return measure_sample_areas(mesh, pick_samples(mesh, params), params.relaxation_steps, params.coverage_rays);
}

}  // namespace sss
