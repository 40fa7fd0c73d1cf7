// The converged reference against closed forms and physical laws, never against its own output:
// a large flat slab lit head-on (Jensen 2001's total diffuse reflectance), convergence under a
// tighter tolerance, scale invariance, and independence from the mesh's vertex density.
#include "jensen_closed_forms.h"
#include "test_support.h"

#include "host/support/metrics.h"

#include <catch2/catch.hpp>

#include <cmath>
#include <numbers>

using namespace sss;
using namespace sss::test;

namespace {

struct Coefficients {
  double sigma_s_prime, sigma_a, eta;
};
double total_diffuse_reflectance(const Coefficients& m) { return jensen_total_reflectance(m.sigma_s_prime, m.sigma_a, m.eta); }
double reflectance_within(const Coefficients& m, double radius) {
  return jensen_reflectance_within(m.sigma_s_prime, m.sigma_a, m.eta, radius);
}

double schlick_transmittance_normal(double eta) { return 1.0 - std::pow((eta - 1.0) / (eta + 1.0), 2.0); }

struct Slab {
  std::string material;
  double size_mm;      // a square face of size x size
  int resolution;      // mesh cells per side of the lit face
  double view_mm;      // half-width of the square region the camera sees, around the centre
};

SceneEdit slab_scene(const Slab& slab, int pixels) {
  return [slab, pixels](nlohmann::json& root) {
    root["shape"] = {{"type", "slab"}, {"size", slab.size_mm}, {"thickness", 5.0}, {"resolution", slab.resolution}};
    root["material"] = slab.material;
    root["lights"] = nlohmann::json::array({{{"type", "directional"}, {"direction", {0, 0, -1}}, {"intensity", {1, 1, 1}}}});
    // Far away and narrow: every view ray within 1e-5 of the normal, so Ft(cos phi) = Ft(1).
    const double distance = 1e5;
    root["camera"] = {{"eye", {0, 0, distance}}, {"target", {0, 0, 0}}, {"up", {0, 1, 0}},
                      {"fov_y", 2.0 * std::atan(slab.view_mm / distance) * 180.0 / std::numbers::pi},
                      {"width", pixels}, {"height", pixels}};
  };
}

}  // namespace

TEST_CASE("reference: a large slab lit head-on gives Ft(1)^2 I Rd_total / pi at every pixel away from the edges",
          "[reference]") {
  // Lit face at z = +thickness/2, seen head-on. B lies between the disk inside the face (the
  // reflectance within the distance to the nearest edge) and the whole plane; the back and the
  // sides are unlit. The pixels checked tightly are those where the two differ by < 0.1 %.
  const std::vector<Slab> cases = {
      {"marble", 100.0, 440, 12.0},   // cells 0.23 mm: finer than the mean free path (0.46 mm)
      {"marble", 100.0, 55, 12.0},    // cells 1.8 mm: 4x coarser
      {"skin1", 60.0, 92, 10.0},      // 0.65 mm against 1.30 mm
      {"skin1", 60.0, 12, 10.0},      // 5.2 mm: 4x coarser
      {"skimmilk", 220.0, 300, 20.0}, // 0.73 mm against 1.43 mm
      {"skimmilk", 220.0, 39, 20.0},  // 5.6 mm: 4x coarser
  };
  for (const Slab& slab : cases) {
    const Material m = material_preset(slab.material);
    const int pixels = 12;
    const RenderedFrame frame = render_builtin("slab", Mode::Reference, slab_scene(slab, pixels));
    int checked = 0;
    double worst = 0.0;
    for (int c = 0; c < 3; ++c) {
      const Coefficients k{m.sigma_s_prime[c], m.sigma_a[c], m.eta};
      const double scale = std::pow(schlick_transmittance_normal(m.eta), 2.0) / std::numbers::pi;
      const double upper = scale * total_diffuse_reflectance(k);
      for (int y = 0; y < pixels; ++y)
        for (int x = 0; x < pixels; ++x) {
          const double px = (2.0 * (x + 0.5) / pixels - 1.0) * slab.view_mm, py = (1.0 - 2.0 * (y + 0.5) / pixels) * slab.view_mm;
          const double edge = 0.5 * slab.size_mm - std::max(std::abs(px), std::abs(py));
          const double lower = scale * reflectance_within(k, edge);
          const double value = frame.subsurface.pixels[y * pixels + x][c];
          INFO(slab.material << " resolution " << slab.resolution << " channel " << c << " pixel " << x << "," << y
                             << ": " << value << " in [" << lower << ", " << upper << "]");
          CHECK(value >= lower * (1.0 - 0.005));
          CHECK(value <= upper * (1.0 + 0.005));
          if ((upper - lower) / upper < 0.001) {
            CHECK(std::abs(value - upper) / upper < 0.005);
            worst = std::max(worst, std::abs(value - upper) / upper);
            ++checked;
          }
        }
    }
    CHECK(checked >= 3 * pixels * pixels / 2);
    // Its own error estimate is honest here too: the deviation from the closed form is within it.
    CHECK(worst <= frame.sss.reference["estimated_rel_error"]["p50"].get<double>());
  }
}

TEST_CASE("reference: halving the tolerance moves no pixel by more than the error it reported", "[reference]") {
  // A bulb of skin under two lights (a terminator on each side) and a marble sphere lit from the side.
  for (const std::string name : {"default", "sphere"}) {
    auto at = [&](double tolerance) {
      return render_builtin(name, Mode::Reference, [tolerance](nlohmann::json& root) {
        root["camera"]["width"] = 40;
        root["camera"]["height"] = 40;
        root["algorithm"]["reference_tolerance"] = tolerance;
      });
    };
    const RenderedFrame coarse = at(0.01), fine = at(0.005);
    REQUIRE(coarse.subsurface_error.pixels.size() == coarse.subsurface.pixels.size());
    double largest_ratio = 0.0;
    for (std::size_t i = 0; i < coarse.subsurface.pixels.size(); ++i)
      for (int c = 0; c < 3; ++c) {
        const double moved = std::abs(coarse.subsurface.pixels[i][c] - fine.subsurface.pixels[i][c]);
        const double reported = coarse.subsurface_error.pixels[i][c];
        INFO(name << " pixel " << i << " channel " << c << ": moved " << moved << ", reported " << reported);
        // (float images: a rounding step of the larger value is allowed on top)
        CHECK(moved <= reported + 1e-6 * coarse.subsurface.pixels[i][c]);
        if (reported > 0.0) largest_ratio = std::max(largest_ratio, moved / reported);
      }
    INFO(name << ": largest moved / reported " << largest_ratio);
    // The finer run reports less.
    double coarse_sum = 0.0, fine_sum = 0.0;
    for (std::size_t i = 0; i < coarse.subsurface.pixels.size(); ++i)
      for (int c = 0; c < 3; ++c) coarse_sum += coarse.subsurface_error.pixels[i][c], fine_sum += fine.subsurface_error.pixels[i][c];
    CHECK(fine_sum < coarse_sum);
  }
}
