#include "host/physics/reference.h"

#include "host/physics/flux_tree.h"
#include "host/support/metrics.h"
#include "host/support/parallel.h"
#include "host/physics/rd_derivatives.h"
#include "host/physics/surface_patches.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <numbers>

namespace sss {

double reference_fresnel_transmittance(double eta, double cos_theta) {
  if (!(cos_theta > 0.0)) return 0.0;
  const double f0 = std::pow((eta - 1.0) / (eta + 1.0), 2.0);
  return 1.0 - (f0 + (1.0 - f0) * std::pow(1.0 - std::min(cos_theta, 1.0), 5.0));
}

std::vector<glm::dvec3> reference_irradiance(const Scene& scene, const SampledSurface& surface) {
  const std::size_t n = surface.samples.positions.size();
  const std::size_t lights = scene.lights.size();
  std::vector<glm::dvec3> irradiance(n, glm::dvec3(0.0));
  for (std::size_t i = 0; i < n; ++i)
    for (std::size_t l = 0; l < lights; ++l)
      irradiance[i] += static_cast<double>(surface.coverage[i * lights + l]) *
                       unoccluded_irradiance(scene, scene.lights[l], glm::dvec3(surface.samples.positions[i]),
                                             glm::dvec3(surface.samples.normals[i]));
  return irradiance;
}

namespace {

// The distance from x to the nearest point of triangle abc (Ericson, Real-Time Collision
// Detection, 5.1.5: the Voronoi regions of the vertices, edges and face).
double triangle_distance(glm::dvec3 x, glm::dvec3 a, glm::dvec3 b, glm::dvec3 c) {
  const glm::dvec3 ab = b - a, ac = c - a, ax = x - a;
  const double d1 = glm::dot(ab, ax), d2 = glm::dot(ac, ax);
  if (d1 <= 0.0 && d2 <= 0.0) return glm::length(x - a);
  const glm::dvec3 bx = x - b;
  const double d3 = glm::dot(ab, bx), d4 = glm::dot(ac, bx);
  if (d3 >= 0.0 && d4 <= d3) return glm::length(x - b);
  const double vc = d1 * d4 - d3 * d2;
  if (vc <= 0.0 && d1 >= 0.0 && d3 <= 0.0) return glm::length(x - (a + d1 / (d1 - d3) * ab));
  const glm::dvec3 cx = x - c;
  const double d5 = glm::dot(ab, cx), d6 = glm::dot(ac, cx);
  if (d6 >= 0.0 && d5 <= d6) return glm::length(x - c);
  const double vb = d5 * d2 - d1 * d6;
  if (vb <= 0.0 && d2 >= 0.0 && d6 <= 0.0) return glm::length(x - (a + d2 / (d2 - d6) * ac));
  const double va = d3 * d6 - d5 * d4;
  if (va <= 0.0 && d4 - d3 >= 0.0 && d5 - d6 >= 0.0)
    return glm::length(x - (b + (d4 - d3) / ((d4 - d3) + (d5 - d6)) * (c - b)));
  const double denominator = 1.0 / (va + vb + vc);
  return glm::length(x - (a + ab * (vb * denominator) + ac * (vc * denominator)));
}

double box_distance(glm::dvec3 x, glm::dvec3 lo, glm::dvec3 hi) {
  return glm::length(glm::max(glm::dvec3(0.0), glm::max(lo - x, x - hi)));
}

// A piece of a patch (the patch itself, a quarter of it, a quarter of that...): the same record
// (its flux error the patch's times the piece's share of its area), and which patch it is of.
struct Piece {
  FluxPatch part;
  uint32_t patch;
};

struct Candidate {
  double key;           // the largest weighted error bound over the channels: the next to refine
  glm::dvec3 estimate;  // of its share of B
  glm::dvec3 error;     // bound of |share - estimate|, given the irradiance model
  glm::dvec3 rd_at_centre;  // Rd(d), for the irradiance model's part of the error
  bool is_piece;
  uint32_t index;       // into the tree's nodes, or the pixel's pieces
  bool operator<(const Candidate& other) const { return key < other.key; }
};

struct PixelIntegral {
  glm::dvec3 b{0.0};
  glm::dvec3 quadrature_error{0.0}, irradiance_error{0.0};  // estimated, of B
  std::size_t refinements = 0;
  bool capped = false;
};

// Eq. (2) at one x_out, B = integral over the surface of E(y) Rd(|x_out - y|) dA, by parts of the
// surface: a node of the tree or a piece of a patch. A part's share is Rd expanded to second
// order about its centre c, integrated against E with its moments (u = y - c):
//   F f(d) - f'(d) r.M1 + 1/2 [f''(d) r.Q.r + f'(d)/d (tr Q - r.Q.r)],  d = |x - c|, r = (x - c)/d,
// and the remainder is at most 1/6 * radius * tr Q * max |D^3 f| over the part (Taylor, with
// |u|^3 <= radius |u|^2), the maximum taken from a non-increasing envelope at the part's nearest
// distance. The part with the largest bound is refined first (a node into its children, a leaf
// into its patches, a piece into four), until in every channel the bounds sum to at most
// tolerance * B (+ tolerance * 1 % of the frame's scale, so that a pixel in the dark does not refine
// forever).
class SurfaceIntegrator {
 public:
  SurfaceIntegrator(const FluxTree& tree, const std::array<DipoleChannel, 3>& channels,
                    const std::array<RdEnvelope, 3>& envelopes, double tolerance, glm::dvec3 scale)
      : tree_(tree), channels_(channels), envelopes_(envelopes), tolerance_(tolerance), scale_(scale) {}

  PixelIntegral integrate(glm::dvec3 x) {
    PixelIntegral result;
    if (tree_.nodes().empty()) return result;
    pieces_.clear();
    heap_.clear();
    glm::dvec3 estimate(0.0), error(0.0);
    auto push = [&](const Candidate& c) {
      heap_.push_back(c);
      std::push_heap(heap_.begin(), heap_.end());
      estimate += c.estimate;
      error += c.error;
    };
    push(node_candidate(x, 0));
    while (!heap_.empty()) {
      bool converged = true;
      for (int c = 0; c < 3; ++c) converged = converged && error[c] <= tolerance_ * (estimate[c] + 1e-2 * scale_[c]);
      if (converged) break;
      if (result.refinements == kMaxRefinements) {
        result.capped = true;
        break;
      }
      std::pop_heap(heap_.begin(), heap_.end());
      const Candidate top = heap_.back();
      heap_.pop_back();
      estimate -= top.estimate;
      error -= top.error;
      ++result.refinements;
      if (!top.is_piece) {
        const FluxNode& node = tree_.nodes()[top.index];
        if (node.count == 0) {
          push(node_candidate(x, node.first));
          push(node_candidate(x, node.second));
        } else {
          for (uint32_t i = node.first; i < node.first + node.count; ++i) {
            push(piece_candidate(x, {tree_.patches()[i], i}));
          }
        }
        continue;
      }
      const Piece piece = pieces_[top.index];  // a copy: pushing may move the pool
      auto mid = [](const glm::dvec3& a, const glm::dvec3& b) { return 0.5 * (a + b); };
      const auto& p = piece.part.corners;
      const auto& e = piece.part.corner_irradiance;
      const std::array<glm::dvec3, 3> pm = {mid(p[0], p[1]), mid(p[1], p[2]), mid(p[2], p[0])};
      const std::array<glm::dvec3, 3> em = {mid(e[0], e[1]), mid(e[1], e[2]), mid(e[2], e[0])};
      const double area = 0.25 * piece.part.area_mm2;
      const glm::dvec3 flux_error = 0.25 * piece.part.flux_error;
      for (const auto& [corners, irradiance] :
           {std::pair{std::array{p[0], pm[0], pm[2]}, std::array{e[0], em[0], em[2]}},
            std::pair{std::array{pm[0], p[1], pm[1]}, std::array{em[0], e[1], em[1]}},
            std::pair{std::array{pm[2], pm[1], p[2]}, std::array{em[2], em[1], e[2]}},
            std::pair{std::array{pm[1], pm[2], pm[0]}, std::array{em[1], em[2], em[0]}}})
        push(piece_candidate(
            x, {{corners, irradiance, area, flux_error, triangle_moments(corners, irradiance, area)}, piece.patch}));
    }
    // Sum the parts afresh rather than trust the running totals' cancellations. The irradiance
    // model's error: each patch's flux error (its linear model against E at its centroid) seen
    // through Rd, summed in quadrature over patches (their errors are independent: occlusion rays
    // near a terminator or a shadow edge, curvature) and linearly over the pieces of one patch.
    glm::dvec3 irradiance_squared(0.0);
    per_patch_.clear();
    for (const Candidate& c : heap_) {
      result.b += c.estimate;
      result.quadrature_error += c.error;
      if (!c.is_piece) {
        irradiance_squared += tree_.nodes()[c.index].flux_error_squared * c.rd_at_centre * c.rd_at_centre;
      } else {
        per_patch_.push_back({pieces_[c.index].patch, pieces_[c.index].part.flux_error * c.rd_at_centre});
      }
    }
    std::sort(per_patch_.begin(), per_patch_.end(), [](const auto& a, const auto& b) { return a.first < b.first; });
    for (std::size_t i = 0; i < per_patch_.size();) {
      glm::dvec3 sum(0.0);
      const uint32_t patch = per_patch_[i].first;
      for (; i < per_patch_.size() && per_patch_[i].first == patch; ++i) sum += per_patch_[i].second;
      irradiance_squared += sum * sum;
    }
    result.irradiance_error = glm::sqrt(irradiance_squared);
    return result;
  }

 private:
  static constexpr std::size_t kMaxRefinements = std::size_t(1) << 18;

  Candidate expanded(glm::dvec3 x, const FluxMoments& m, double near_mm) const {
    Candidate c{};
    const glm::dvec3 offset = x - m.centre;
    const double d = glm::length(offset);
    const glm::dvec3 r = d > 0.0 ? offset / d : glm::dvec3(1.0, 0.0, 0.0);
    for (int k = 0; k < 3; ++k) {
      const RdJet f = dipole_rd_jet(channels_[k], d);
      const double trace = m.second[k][0][0] + m.second[k][1][1] + m.second[k][2][2];
      const double radial = glm::dot(r, m.second[k] * r);
      const double tangential_curvature = d > 1e-9 * channels_[k].z_r ? f.d1 / d : f.d2;  // f'/d -> f''(0)
      c.estimate[k] = m.flux[k] * f.f - f.d1 * glm::dot(r, m.first[k]) +
                      0.5 * (f.d2 * radial + tangential_curvature * (trace - radial));
      c.error[k] = m.radius * trace * envelopes_[k].third(near_mm) / 6.0;
      c.rd_at_centre[k] = f.f;
      c.key = std::max(c.key, c.error[k] / scale_[k]);
    }
    return c;
  }

  Candidate node_candidate(glm::dvec3 x, uint32_t index) const {
    const FluxNode& n = tree_.nodes()[index];
    Candidate c = expanded(x, n.moments, box_distance(x, n.lo, n.hi));
    c.is_piece = false;
    c.index = index;
    return c;
  }

  Candidate piece_candidate(glm::dvec3 x, const Piece& piece) {
    const auto& p = piece.part.corners;
    Candidate c = expanded(x, piece.part.moments, triangle_distance(x, p[0], p[1], p[2]));
    c.is_piece = true;
    c.index = static_cast<uint32_t>(pieces_.size());
    pieces_.push_back(piece);
    return c;
  }

  const FluxTree& tree_;
  const std::array<DipoleChannel, 3>& channels_;
  const std::array<RdEnvelope, 3>& envelopes_;
  double tolerance_;
  glm::dvec3 scale_;
  std::vector<Piece> pieces_;
  std::vector<Candidate> heap_;
  std::vector<std::pair<uint32_t, glm::dvec3>> per_patch_;
};

// The irradiance model's resolution: patches of 4.5 times the shortest mean free path at the
// default tolerance, finer as sqrt(tolerance) (the linear model's error is second order in the
// edge), but no more than about kMaxPatches over the surface.
constexpr double kDefaultTolerance = 0.01;
constexpr double kMaxPatches = 4e6;

double patch_edge_mm(const Scene& scene, const Mesh& mesh, double tolerance) {
  double mean_free_path = INFINITY;
  for (int c = 0; c < 3; ++c)
    mean_free_path = std::min(mean_free_path, 1.0 / (scene.material.sigma_s_prime[c] + scene.material.sigma_a[c]));
  const double edge = 4.5 * mean_free_path * std::sqrt(tolerance / kDefaultTolerance);
  // A patch of edge h has about 0.43 h^2 of area.
  const double area_mm2 = surface_area(mesh) * scene.mm_per_unit * scene.mm_per_unit;
  return std::max(edge, std::sqrt(area_mm2 / (0.43 * kMaxPatches)));
}

}  // namespace

SubsurfaceResult reference_subsurface(const PreparedFrame& frame) {
  const Scene& scene = frame.scene;
  const double tolerance = scene.algorithm.reference_tolerance;
  SubsurfaceResult result;
  auto t0 = std::chrono::steady_clock::now();
  PatchSettings settings;
  settings.edge_mm = patch_edge_mm(scene, frame.mesh, tolerance);
  settings.refine_fraction = 2.0 * tolerance;
  PatchStats stats;
  const FluxTree tree(surface_patches(scene, frame.mesh, *frame.rays, settings, &stats), scene.mm_per_unit);
  result.pass1_ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();

  // Eqs. (2) and (1) for each pixel, with the analytic Rd. The error weights and floor per channel:
  // the largest B a flat surface under the brightest irradiance can reach.
  t0 = std::chrono::steady_clock::now();
  const std::array<DipoleChannel, 3> channels = dipole_channels(scene.material);
  glm::vec3 lo(std::numeric_limits<float>::max()), hi(-std::numeric_limits<float>::max());
  for (glm::vec3 p : frame.mesh.positions) lo = glm::min(lo, p), hi = glm::max(hi, p);
  const double diagonal_mm = 1.01 * glm::length(glm::dvec3(hi - lo)) * scene.mm_per_unit;
  const std::array<RdEnvelope, 3> envelopes = {RdEnvelope(channels[0], diagonal_mm), RdEnvelope(channels[1], diagonal_mm),
                                               RdEnvelope(channels[2], diagonal_mm)};
  glm::dvec3 scale;
  for (int c = 0; c < 3; ++c)
    scale[c] = std::max(stats.max_irradiance[c] * dipole_reflectance_within(channels[c], INFINITY), 1e-300);
  result.radiance.resize(frame.pixels.size());
  result.radiance_error.resize(frame.pixels.size());
  std::vector<glm::dvec3> b(frame.pixels.size()), quadrature(frame.pixels.size()), irradiance(frame.pixels.size());
  std::vector<std::size_t> refinements(frame.pixels.size());
  std::vector<char> capped(frame.pixels.size());
  Progress progress("reference pass 2", frame.pixels.size());
  parallel_for(frame.pixels.size(), 16, [&](std::size_t begin, std::size_t end) {
    SurfaceIntegrator integrator(tree, channels, envelopes, tolerance, scale);
    for (std::size_t p = begin; p < end; ++p) {
      const PixelIntegral integral = integrator.integrate(glm::dvec3(frame.pixels[p].position) * scene.mm_per_unit);
      const double cos_phi = glm::dot(glm::dvec3(frame.pixels[p].normal), glm::dvec3(frame.pixels[p].view));
      const double ft_over_pi = reference_fresnel_transmittance(scene.material.eta, cos_phi) / std::numbers::pi;
      b[p] = integral.b;
      quadrature[p] = integral.quadrature_error;
      irradiance[p] = integral.irradiance_error;
      refinements[p] = integral.refinements;
      capped[p] = integral.capped;
      result.radiance[p] = glm::vec3(integral.b * ft_over_pi);
      result.radiance_error[p] = glm::vec3((integral.quadrature_error + integral.irradiance_error) * ft_over_pi);
    }
  }, &progress);
  result.pass2_ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();

  // The estimated relative error of B over the pixels whose B is above 1 % of the frame's peak.
  glm::dvec3 peak(0.0);
  for (const glm::dvec3& v : b) peak = glm::max(peak, v);
  std::vector<double> relative, relative_quadrature, relative_irradiance;
  double refinement_sum = 0.0;
  for (std::size_t p = 0; p < b.size(); ++p) {
    refinement_sum += static_cast<double>(refinements[p]);
    for (int c = 0; c < 3; ++c)
      if (b[p][c] > 0.01 * peak[c]) {
        relative.push_back((quadrature[p][c] + irradiance[p][c]) / b[p][c]);
        relative_quadrature.push_back(quadrature[p][c] / b[p][c]);
        relative_irradiance.push_back(irradiance[p][c] / b[p][c]);
      }
  }
  result.stl_count = result.asl_count = static_cast<int>(tree.patches().size());
  result.sampling = "surface patches";
  result.reference = {
      {"tolerance", tolerance},
      {"patch_edge_mm", stats.edge_mm},
      {"base_patches", stats.base_patches},
      {"patches", stats.patches},
      {"lit_patches", tree.patches().size()},
      {"irradiance_points", stats.irradiance_points},
      {"mean_refinements_per_pixel", b.empty() ? 0.0 : refinement_sum / static_cast<double>(b.size())},
      {"pixels_at_refinement_cap", std::count(capped.begin(), capped.end(), 1)},
      {"estimated_rel_error", {{"p50", quantile(relative, 0.5)}, {"p99", quantile(relative, 0.99)},
                               {"max", relative.empty() ? 0.0 : *std::max_element(relative.begin(), relative.end())},
                               {"quadrature_p99", quantile(relative_quadrature, 0.99)},
                               {"irradiance_p99", quantile(relative_irradiance, 0.99)}}},
  };
  return result;
}

}  // namespace sss
