// Rd's near field taken from the pixels' own irradiance (host/physics/dipole.h far_field_rd,
// near_field_reflectance; host/physics/near_field.h near_field_radiance) against closed forms:
// near and far together keep Jensen's total diffuse reflectance, the near field's limits, its
// screen-space integral across a shadow's edge against a quadrature of the dipole, and float mode
// on lit slabs whose samples are 4x coarser than the mean free path (on a grid, and picked from a
// fine mesh) against the slab's closed form. (A uniformly lit plane sampled on a coarse grid:
// test_footprint.cpp.)
#include "host/physics/dipole.h"
#include "host/physics/fresnel.h"
#include "host/physics/near_field.h"
#include "jensen_closed_forms.h"
#include "simpson.h"
#include "test_support.h"

#include <catch2/catch.hpp>

#include <cmath>
#include <numbers>

using namespace sss;
using namespace sss::test;

namespace {


// Integral of 2 pi r g(r) over the disk of `radius`, in u = sqrt(r) so that the peak near r = 0
// gets the nodes it needs.
template <class F>
double over_disk(const F& g, double radius) {
  return simpson([&](double u) { return 2.0 * u * 2.0 * std::numbers::pi * u * u * g(u * u); }, 0.0, std::sqrt(radius), 4000);
}

// Out to where what is left of Rd is below 1e-6 of the total.
double energy_radius(const Material& m, int c) {
  const double total = jensen_total_reflectance(m.sigma_s_prime[c], m.sigma_a[c], m.eta);
  double radius = 1.0;
  while (total - jensen_reflectance_within(m.sigma_s_prime[c], m.sigma_a[c], m.eta, radius) > 1e-6 * total) radius *= 1.5;
  return radius;
}

}  // namespace

TEST_CASE("near field: its reflectance and the far field's integral add up to Jensen's total diffuse reflectance",
          "[near_field]") {
  for (const char* name : {"marble", "skin1", "skimmilk"}) {
    const Material m = material_preset(name);
    for (int c = 0; c < 3; ++c) {
      const DipoleChannel channel = dipole_channel(m.sigma_s_prime[c], m.sigma_a[c], m.eta);
      const double total = jensen_total_reflectance(m.sigma_s_prime[c], m.sigma_a[c], m.eta);
      for (double radius : {0.1 * channel.z_r, channel.z_r, 5.0 * channel.z_r}) {
        const double reach = energy_radius(m, c) + 10.0 * radius;
        const double near = near_field_reflectance(channel, radius);
        const double far = over_disk([&](double r) { return far_field_rd(channel, radius, r); }, reach);
        // And through a footprint as the table holds it (the Gaussian has unit mass).
        const double sigma = channel.z_r;
        const double far_footprint = over_disk([&](double r) { return footprint_rd(channel, sigma, r, radius); }, reach + 8.0 * sigma);
        INFO(name << " channel " << c << " radius " << radius << ": near " << near << " far " << far);
        CHECK(near > 0.0);
        CHECK(near + far == Approx(total).epsilon(2e-4));
        CHECK(near + far_footprint == Approx(total).epsilon(2e-4));
      }
    }
  }
}

TEST_CASE("near field: across a shadow's edge on a plane, the pixels' integral follows the half-plane's quadrature",
          "[near_field]") {
  // A plane z = 0 seen head-on from 10 mm in 0.03 mm pixels, lit (E = 1) where x < 0: at x_out the
  // near field is E times the integral of K = Rd w over the lit half-plane, from R_near / 2 at the
  // edge to R_near deep in the light and 0 deep in the shadow. E(x_out) alone would be wrong by
  // R_near / 2 at the edge, point taps of the subsampled window (3 pixels apart here) by 5 %.
  Scene scene;
  scene.material = material_preset("skimmilk");
  scene.mm_per_unit = 1.0;
  const int size = 128;
  const double pixel_mm = 0.03, radius = 0.3;
  scene.camera.eye = {0.0f, 0.0f, 10.0f};
  scene.camera.width = scene.camera.height = size;
  scene.camera.fov_y_degrees = static_cast<float>(2.0 * std::atan(0.5 * size * pixel_mm / 10.0) * 180.0 / std::numbers::pi);
  std::vector<PixelHit> pixels;
  std::vector<glm::vec3> irradiance;
  for (int y = 0; y < size; ++y)
    for (int x = 0; x < size; ++x) {
      const glm::vec3 position(static_cast<float>((x + 0.5 - 0.5 * size) * pixel_mm), static_cast<float>((0.5 * size - y - 0.5) * pixel_mm), 0.0f);
      pixels.push_back({static_cast<uint32_t>(y * size + x), position, glm::vec3(0, 0, 1), glm::normalize(scene.camera.eye - position)});
      irradiance.push_back(glm::vec3(position.x < 0.0f ? 1.0f : 0.0f));
    }
  const Material& m = scene.material;
  const double reach = 6.0 * radius;
  auto kernel_over = [&](int c, double x0, double x_end) {  // K over x in [-reach, x_end] around (x0, 0)
    return simpson([&](double x) {
      return simpson([&](double yy) {
        const double r = std::hypot(x - x0, yy);
        return jensen_rd(m.sigma_s_prime[c], m.sigma_a[c], m.eta, r) * std::exp(-r * r / (2.0 * radius * radius));
      }, -reach, reach, 400);
    }, x0 - reach, x_end, 400);
  };
  std::array<double, 3> plane{};
  for (int c = 0; c < 3; ++c) plane[c] = kernel_over(c, 0.0, reach);
  const std::vector<glm::vec3> radiance = near_field_radiance(pixels, irradiance, scene, radius, plane);
  const float f0 = normal_incidence_reflectance(m.eta);
  for (int x : {44, 54, 60, 63, 64, 67, 74, 84}) {
    const std::size_t p = static_cast<std::size_t>(size / 2) * size + x;
    const double x0 = pixels[p].position.x;
    const double transmit = (1.0 - schlick(f0, glm::dot(pixels[p].normal, pixels[p].view))) / std::numbers::pi;
    for (int c = 0; c < 3; ++c) {
      const double expected = transmit * kernel_over(c, x0, std::min(0.0, x0 + reach));
      INFO("x_out " << x0 << " mm, channel " << c << ": expected " << expected << ", got " << radiance[p][c]);
      CHECK(std::abs(radiance[p][c] - expected) < 0.01 * transmit * plane[c]);
    }
  }
}

TEST_CASE("near field: a small radius takes Rd(0) 2 pi R^2, a large one all of Rd, none leaves Rd whole", "[near_field]") {
  const Material m = material_preset("skin1");
  for (int c = 0; c < 3; ++c) {
    const DipoleChannel channel = dipole_channel(m.sigma_s_prime[c], m.sigma_a[c], m.eta);
    const double total = jensen_total_reflectance(m.sigma_s_prime[c], m.sigma_a[c], m.eta);
    // The Gaussian weight integrates to 2 pi R^2 over the plane; Rd is flat over R << z_r.
    const double small = 1e-3 * channel.z_r;
    CHECK(near_field_reflectance(channel, small) ==
          Approx(dipole_rd(channel, 0.0) * 2.0 * std::numbers::pi * small * small).epsilon(1e-4));
    CHECK(near_field_reflectance(channel, 1e4 * energy_radius(m, c)) == Approx(total).epsilon(1e-4));
    CHECK(near_field_reflectance(channel, 0.0) == 0.0);
    for (double r : {0.0, channel.z_r, 10.0 * channel.z_r}) CHECK(far_field_rd(channel, 0.0, r) == dipole_rd(channel, r));
    CHECK(far_field_rd(channel, channel.z_r, 0.0) == 0.0);  // all of Rd at r = 0 is the pixel's
  }
}

TEST_CASE("near field: float mode on a marble slab whose samples are 4x coarser than the mean free path is within 5 % of "
          "the closed form, on a grid mesh and picked from a fine one",
          "[near_field]") {
  // A square slab 51.2 mm wide, 1.83 mm thick, lit and seen head-on (Ft(cos) = Ft(1) both ways):
  // 2048 samples over its surface are 1.83 mm apart, 4x marble's longest mean free path. Away from
  // the edges (truncation below 1 % of the total) B is E Rd_total, L = Ft(1)^2 I Rd_total / pi.
  for (int resolution : {28, 256}) {  // the mesh is the sample grid; a 0.2 mm mesh the STL subsamples
    const double size = 51.2, view = 25.6;
    const int pixels = 48;
    const Scene scene = edited_scene("slab", [&](nlohmann::json& root) {
      root["shape"] = {{"type", "slab"}, {"size", size}, {"thickness", 1.83}, {"resolution", resolution}};
      root["material"] = "marble";
      root["lights"] = nlohmann::json::array({{{"type", "directional"}, {"direction", {0, 0, -1}}, {"intensity", {1, 1, 1}}}});
      const double distance = 1e5;
      root["camera"] = {{"eye", {0, 0, distance}}, {"target", {0, 0, 0}}, {"up", {0, 1, 0}},
                        {"fov_y", 2.0 * std::atan(view / distance) * 180.0 / std::numbers::pi},
                        {"width", pixels}, {"height", pixels}};
    });
    const PreparedFrame inputs = prepare_frame(scene);
    const RenderedFrame frame = render_frame(inputs, Mode::Float);
    REQUIRE(frame.sss.near_field_radius_mm > 0.0);
    const Material& m = scene.material;
    const double ft = 1.0 - std::pow((m.eta - 1.0) / (m.eta + 1.0), 2.0);
    int checked = 0;
    double worst = 0.0;
    for (const PixelHit& hit : inputs.pixels) {
      const glm::dvec3 x = glm::dvec3(hit.position) * scene.mm_per_unit;
      if (hit.normal.z < 0.99f) continue;  // the lit face
      const double edge = 0.5 * size - std::max(std::abs(x.x), std::abs(x.y));
      for (int c = 0; c < 3; ++c) {
        const double total = jensen_total_reflectance(m.sigma_s_prime[c], m.sigma_a[c], m.eta);
        if (jensen_reflectance_within(m.sigma_s_prime[c], m.sigma_a[c], m.eta, edge) < 0.99 * total) continue;
        const double expected = ft * ft * total / std::numbers::pi;
        worst = std::max(worst, std::abs(frame.subsurface.pixels[hit.pixel][c] - expected) / expected);
        ++checked;
      }
    }
    INFO("mesh resolution " << resolution << ": " << checked << " pixel channels, worst " << worst);
    CHECK(checked > pixels * pixels / 2);  // the red channel reaches the edges from fewer pixels
    CHECK(worst < 0.05);
  }
}
