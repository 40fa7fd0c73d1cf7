// Numerical stability at the extremes (design card, last line): for each case, every mode runs,
// nothing is NaN or Inf, and fixed point agrees with float or reports its saturation.
// README.md, "Numerical stability", has the table of what happens in each case.
#include "test_support.h"

#include "host/support/metrics.h"
#include "host/accel/profile.h"
#include "host/scene/procedural.h"

#include <catch2/catch.hpp>

#include <cmath>
#include <filesystem>
#include <fstream>

using namespace sss;
using namespace sss::test;

namespace {

bool finite(const Image& image) {
  for (glm::vec3 v : image.pixels)
    if (!std::isfinite(v.r) || !std::isfinite(v.g) || !std::isfinite(v.b) || v.r < 0.0f || v.g < 0.0f || v.b < 0.0f)
      return false;
  return true;
}

struct Outcome {
  RenderedFrame reference, floating, fixed;
  uint64_t saturations = 0;
};

Outcome render_all(const Scene& scene) {
  auto profile = load_profile("default");
  const PreparedFrame inputs = prepare_frame(scene);
  Outcome o{render_frame(inputs, Mode::Reference), render_frame(inputs, Mode::Float), render_frame(inputs, Mode::Fixed, profile.get())};
  o.saturations = profile->total_saturations();
  return o;
}

void small(nlohmann::json& root) {
  root["camera"]["width"] = 48;
  root["camera"]["height"] = 48;
}

// Every mode finite; fixed within 45 dB of float (its 55 dB target less margin for small
// images) unless it reports saturation.
void check(const Outcome& o, const std::string& what) {
  INFO(what);
  CHECK(finite(o.reference.beauty));
  CHECK(finite(o.floating.beauty));
  CHECK(finite(o.fixed.beauty));
  CHECK(finite(o.fixed.subsurface));
  if (o.saturations == 0) {
    const ImageError e = image_error(o.fixed.subsurface, o.floating.subsurface);
    CHECK((e.psnr_db > 45.0 || e.rmse == 0.0));
  }
}

}  // namespace

TEST_CASE("stability: albedo near 1 (sigma_a -> 0, long tails) and near 0", "[stability]") {
  for (double sigma_a : {0.0, 1e-6, 50.0}) {
    const Outcome o = render_all(edited_scene("default", [&](nlohmann::json& r) {
      small(r);
      r["material"] = {{"sigma_s_prime", {1.0, 1.0, 1.0}}, {"sigma_a", {sigma_a, sigma_a, sigma_a}}, {"eta", 1.3}};
    }));
    check(o, "sigma_a " + std::to_string(sigma_a));
  }
}

TEST_CASE("stability: eta = 1 and a large eta", "[stability]") {
  for (double eta : {1.0, 1.0001, 3.0}) {
    const Outcome o = render_all(edited_scene("default", [&](nlohmann::json& r) {
      small(r);
      r["material"] = {{"preset", "skin1"}, {"eta", eta}};
    }));
    check(o, "eta " + std::to_string(eta));
  }
}

TEST_CASE("stability: zero irradiance (no lights, black lights) gives a black SSS term", "[stability]") {
  for (const char* lights : {"[]", "[{\"type\": \"directional\", \"direction\": [0, 0, -1], \"intensity\": 0}]"}) {
    const Outcome o = render_all(edited_scene("default", [&](nlohmann::json& r) {
      small(r);
      r["lights"] = nlohmann::json::parse(lights);
    }));
    check(o, lights);
    CHECK(image_sum(o.fixed.subsurface) == 0.0);
    CHECK(image_sum(o.floating.subsurface) == 0.0);
    CHECK(o.fixed.sss.asl_count == 0);  // nothing above a zero threshold
  }
}

TEST_CASE("stability: many lights (40 coverage fields) in float; beyond the profile refused in fixed", "[stability]") {
  const Scene scene = edited_scene("default", [](nlohmann::json& r) {
    small(r);
    nlohmann::json lights = nlohmann::json::array();
    for (int l = 0; l < 40; ++l) {
      const double a = 0.157 * l;
      lights.push_back({{"type", "directional"}, {"direction", {std::cos(a), -0.3, std::sin(a)}}, {"intensity", 0.05}});
    }
    r["lights"] = lights;
  });
  const PreparedFrame inputs = prepare_frame(scene);
  const RenderedFrame reference = render_frame(inputs, Mode::Reference), floating = render_frame(inputs, Mode::Float);
  CHECK(finite(floating.beauty));
  CHECK(image_error(floating.subsurface, reference.subsurface).rel_rmse < 0.01);  // the 33rd-40th lights count too
  auto profile = load_profile("default");
  REQUIRE_THROWS_WITH(render_frame(inputs, Mode::Fixed, profile.get()), Catch::Contains("light count of 40"));
}

TEST_CASE("stability: tiny and huge scene scales", "[stability]") {
  for (double k : {1e-3, 1e3}) {
    const Outcome o = render_all(edited_scene("default", [&](nlohmann::json& r) {
      small(r);
      r["mm_per_unit"] = k;
      const Material m = material_preset("skin1");
      std::vector<double> s(m.sigma_s_prime.begin(), m.sigma_s_prime.end()), a(m.sigma_a.begin(), m.sigma_a.end());
      for (double& v : s) v /= k;
      for (double& v : a) v /= k;
      r["material"] = {{"sigma_s_prime", s}, {"sigma_a", a}, {"eta", m.eta}};
    }));
    check(o, "scale " + std::to_string(k));
    CHECK(o.saturations == 0);  // the host's normalisation makes the scale invisible to the kernels
  }
}

TEST_CASE("stability: degenerate geometry (zero-area faces, zero normals, duplicated vertices, one triangle)",
          "[stability]") {
  const std::string dir = (std::filesystem::temp_directory_path() / "sss_stability").string();
  std::filesystem::create_directories(dir);
  auto write = [&](const std::string& name, const std::string& text) {
    std::ofstream(dir + "/" + name) << text;
    return dir + "/" + name;
  };
  const std::string one_triangle = write("triangle.obj", "v -10 -10 0\nv 10 -10 0\nv 0 10 0\nf 1 2 3\n");
  // A quad split in two, one vertex duplicated, a zero-area face and an isolated vertex.
  const std::string degenerate =
      write("degenerate.obj", "v -10 -10 0\nv 10 -10 0\nv 10 10 0\nv -10 10 0\nv 10 10 0\nv 50 50 50\n"
                              "f 1 2 3\nf 1 5 4\nf 1 1 2\n");
  for (const std::string& mesh : {one_triangle, degenerate}) {
    const Outcome o = render_all(edited_scene("default", [&](nlohmann::json& r) {
      small(r);
      r.erase("shape");
      r["mesh"] = mesh;
      r["lights"] = nlohmann::json::parse("[{\"type\": \"directional\", \"direction\": [0, 0, -1], \"intensity\": 1}]");
    }));
    check(o, mesh);
    CHECK(o.floating.sss.virtual_points > 0);  // fewer vertices than the STL: virtual points fill it
  }
}

TEST_CASE("stability: a point light on the surface and far away", "[stability]") {
  for (const char* position : {"[0, 0, 0]", "[15, 0, 0]", "[0, 0, 5000]"}) {
    const Outcome o = render_all(edited_scene("default", [&](nlohmann::json& r) {
      small(r);
      r["lights"] = {{{"type", "point"}, {"position", nlohmann::json::parse(position)}, {"intensity", 500.0}}};
    }));
    check(o, position);
  }
}
