// RenderedFrame-level properties of the two passes that follow from physics, not from the code's output.
#include "test_support.h"

#include "hls/kernels/compactor.h"
#include "hls/kernels/sampler.h"
#include "host/support/metrics.h"
#include "host/scene/ray_scene.h"

#include <catch2/catch.hpp>

#include <cstdlib>

using namespace sss;
using namespace sss::test;

namespace {

// A float sampler configuration with the given lights and F0.
hls::SamplerConfig<float> sampler_with(std::vector<hls::SamplerLight<float>> lights, float f0) {
  hls::SamplerConfig<float> config;
  config.lights = std::move(lights);
  config.one_minus_f0 = 1.0f - f0;
  config.rsqrt_seeds = hls::make_rsqrt_seed_rom<float>(config.formats.rsqrt);
  return config;
}

void small_image(nlohmann::json& root, int size) {
  root["camera"]["width"] = size;
  root["camera"]["height"] = size;
}

}  // namespace

TEST_CASE("render: the SSS term converges to reference as the STL grows, at constant energy", "[render]") {
  // A finely tessellated bulb (about 7,800 vertices) so that the STL really subsamples it.
  auto scene_with = [](int stl) {
    return [stl](nlohmann::json& root) {
      small_image(root, 64);
      root["shape"]["resolution"] = 72;
      root["algorithm"]["stl_capacity"] = stl;
      root["algorithm"]["asl_capacity"] = stl;
    };
  };
  const RenderedFrame reference = render_builtin("default", Mode::Reference, scene_with(2048));
  const double reference_energy = image_sum(reference.subsurface);
  double previous_error = INFINITY;
  for (int stl : {64, 256, 1024, 4096}) {
    const RenderedFrame frame = render_builtin("default", Mode::Float, scene_with(stl));
    const double error = image_error(frame.subsurface, reference.subsurface).rel_rmse;
    INFO("STL " << stl << ": rel. RMSE " << error);
    CHECK(error < previous_error);
    // The area weights sum to the surface area, so the total subsurface light does not follow
    // the sample count: within 10 % already at 64 samples.
    CHECK(image_sum(frame.subsurface) == Approx(reference_energy).epsilon(0.10));
    previous_error = error;
  }
}

TEST_CASE("render: scaling the scene by k and the coefficients by 1/k leaves the image unchanged", "[render]") {
  // The dipole depends on sigma * r only (Rd scales as sigma^2, areas as k^2): scale invariance.
  for (Mode mode : {Mode::Reference, Mode::Float}) {
    const RenderedFrame base = render_builtin("default", mode, [](nlohmann::json& root) { small_image(root, 64); });
    for (double k : {0.01, 100.0}) {
      const RenderedFrame scaled = render_builtin("default", mode, [k](nlohmann::json& root) {
        small_image(root, 64);
        root["mm_per_unit"] = k;
        const Material m = material_preset(root["material"].get<std::string>());
        std::vector<double> s(m.sigma_s_prime.begin(), m.sigma_s_prime.end()), a(m.sigma_a.begin(), m.sigma_a.end());
        for (double& v : s) v /= k;
        for (double& v : a) v /= k;
        root["material"] = {{"sigma_s_prime", s}, {"sigma_a", a}, {"eta", m.eta}};
      });
      INFO(mode_name(mode) << " k = " << k);
      CHECK(image_error(scaled.subsurface, base.subsurface).rel_rmse < 1e-4);
      CHECK(image_error(scaled.beauty, base.beauty).rel_rmse < 1e-4);
      // The same, with the geometry itself scaled (object and camera) instead of the unit.
      const RenderedFrame resized = render_builtin("default", mode, [k](nlohmann::json& root) {
        small_image(root, 64);
        root["transform"] = {{"scale", k}};
        for (const char* point : {"eye", "target"})
          for (auto& coordinate : root["camera"][point]) coordinate = coordinate.get<double>() * k;
        root["mm_per_unit"] = 1.0 / k;
      });
      CHECK(image_error(resized.subsurface, base.subsurface).rel_rmse < 1e-4);
    }
  }
}

TEST_CASE("render: the table costs almost no accuracy at 1024 entries and clearly more below 100 (paper Fig. 4)",
          "[render]") {
  // Against Rd evaluated directly on the same samples (float-analytic, point footprint): what the
  // table alone costs, apart from the sampling error that the converged reference also sees.
  auto with_table = [](int size) {
    return [size](nlohmann::json& root) {
      small_image(root, 96);
      root["algorithm"]["table_size"] = size;
      root["algorithm"]["footprint"] = "point";
    };
  };
  const RenderedFrame reference = render_builtin("default", Mode::FloatAnalytic, with_table(1024));
  auto error = [&](int size) {
    return image_error(render_builtin("default", Mode::Float, with_table(size)).subsurface, reference.subsurface).rel_rmse;
  };
  const double e1024 = error(1024), e64 = error(64), e16 = error(16);
  INFO("rel. RMSE of the SSS term: 1024 -> " << e1024 << ", 64 -> " << e64 << ", 16 -> " << e16);
  // Below half a grey level of an 8-bit image at mid-range (0.5 / 128 = 0.4 %).
  CHECK(e1024 < 0.004);
  CHECK(e64 > 3.0 * e1024);
  CHECK(e16 > e64);
}

TEST_CASE("render: the same scene gives the same bits whatever the number of threads", "[render]") {
  auto render_with_threads = [](const char* threads) {
    setenv("SSS_THREADS", threads, 1);
    RenderedFrame frame = render_builtin("default", Mode::Float, [](nlohmann::json& root) { small_image(root, 64); });
    unsetenv("SSS_THREADS");
    return frame;
  };
  const RenderedFrame one = render_with_threads("1"), two = render_with_threads("2"), three = render_with_threads("3");
  CHECK(one.beauty.pixels == two.beauty.pixels);
  CHECK(one.beauty.pixels == three.beauty.pixels);
}

TEST_CASE("render: a fully occluded light gives zero irradiance", "[render]") {
  // Two parallel squares, z = 0 (receiver) and z = 1 (blocker), both facing +z; a light from +z.
  Mesh mesh;
  mesh.positions = {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}, {-1, -1, 1}, {2, -1, 1}, {2, 2, 1}, {-1, 2, 1}};
  mesh.triangles = {{0, 1, 2}, {0, 2, 3}, {4, 5, 6}, {4, 6, 7}};
  mesh.normals.assign(8, glm::vec3(0, 0, 1));
  const RayScene rays(mesh);
  Light light;
  light.direction = {0, 0, -1};
  // Every vertex a sample with its own point as its only coverage point.
  const SampleSet samples = all_vertices(mesh, 0, 1, 0, 1);
  const std::vector<float> coverage = rays.coverage(samples, {light});
  for (int v = 0; v < 4; ++v) CHECK(coverage[v] == 0.0f);
  for (int v = 4; v < 8; ++v) CHECK(coverage[v] == 1.0f);

  hls::Stream<hls::StlEntry<float>> stl("stl");
  hls::Stream<float> coverage_stream("coverage");
  for (int v = 0; v < 8; ++v) {
    stl.write({{mesh.positions[v].x, mesh.positions[v].y, mesh.positions[v].z}, {0, 0, 1}, 1.0f});
    coverage_stream.write(coverage[v]);
  }
  const hls::SamplerConfig<float> config = sampler_with({{false, {0, 0, 1}, 1.0f, {1, 1, 1}}}, 0.04f);
  hls::Stream<hls::IrradianceSample<float>> out("irradiance");
  hls::sampler(stl, coverage_stream, out, 8, config);
  for (int v = 0; v < 8; ++v) {
    const hls::IrradianceSample<float> s = out.read();
    if (v < 4) CHECK(hls::max_channel(s.irradiance) == 0.0f);
    else CHECK(s.irradiance.g == Approx(1.0f - 0.04f));  // normal incidence: E = L * Ft(1) * 1
  }
}

TEST_CASE("render: a sample's coverage is the fraction of its area that sees the light, across a shadow's edge", "[render]") {
  // A unit square at z = 0 (a 48 x 48 grid of quads) under a blocker at z = 0.5 whose edge runs
  // along x + 0.3 y = 0.6, lit straight down: the lit part of the square is x + 0.3 y > 0.6.
  constexpr int kCells = 48;
  Mesh receiver;
  for (int j = 0; j <= kCells; ++j)
    for (int i = 0; i <= kCells; ++i) receiver.positions.push_back({float(i) / kCells, float(j) / kCells, 0.0f});
  for (int j = 0; j < kCells; ++j)
    for (int i = 0; i < kCells; ++i) {
      const unsigned a = j * (kCells + 1) + i, b = a + 1, c = a + kCells + 1, d = c + 1;
      receiver.triangles.push_back({a, b, d});
      receiver.triangles.push_back({a, d, c});
    }
  receiver.normals.assign(receiver.positions.size(), glm::vec3(0, 0, 1));
  Mesh scene = receiver;
  const unsigned first = static_cast<unsigned>(scene.positions.size());
  for (glm::vec3 p : {glm::vec3(-1, -1, 0.5f), glm::vec3(0.9f, -1, 0.5f), glm::vec3(0, 2, 0.5f), glm::vec3(-1, 2, 0.5f)}) {
    scene.positions.push_back(p);
    scene.normals.push_back({0, 0, 1});
  }
  scene.triangles.push_back({first, first + 1, first + 2});
  scene.triangles.push_back({first, first + 2, first + 3});
  const RayScene rays(scene);
  Light light;
  light.direction = {0, 0, -1};
  auto lit = [](double x, double y) { return x + 0.3 * y > 0.6; };

  // The independent measure: a sample's area on a plane is its Voronoi cell (build_sample_set
  // gives each element to its nearest sample); its lit fraction by a fine grid of points.
  auto coverage_error = [&](int rays_per_sample, double& mean_error, double& lit_area) {
    AlgorithmParams params;
    params.stl_capacity = 144;
    params.coverage_rays = rays_per_sample;
    const SampleSet set = build_sample_set(receiver, params);
    const std::vector<float> coverage = rays.coverage(set, {light});
    const std::size_t n = set.positions.size();
    std::vector<double> points(n, 0.0), lit_points(n, 0.0);
    constexpr int kProbe = 400;
    for (int j = 0; j < kProbe; ++j)
      for (int i = 0; i < kProbe; ++i) {
        const double x = (i + 0.5) / kProbe, y = (j + 0.5) / kProbe;
        std::size_t nearest = 0;
        double best = 1e30;
        for (std::size_t s = 0; s < n; ++s) {
          const double dx = set.positions[s].x - x, dy = set.positions[s].y - y;
          if (dx * dx + dy * dy < best) best = dx * dx + dy * dy, nearest = s;
        }
        points[nearest] += 1.0;
        if (lit(x, y)) lit_points[nearest] += 1.0;
      }
    int straddling = 0;
    mean_error = 0.0, lit_area = 0.0;
    for (std::size_t s = 0; s < n; ++s) {
      lit_area += coverage[s] * set.areas[s];
      const double fraction = lit_points[s] / points[s];
      if (fraction > 0.05 && fraction < 0.95) ++straddling, mean_error += std::abs(coverage[s] - fraction);
    }
    mean_error /= std::max(straddling, 1);
    return straddling;
  };
  double mean_error = 0.0, lit_area = 0.0;
  const int straddling = coverage_error(8, mean_error, lit_area);
  INFO("straddling samples " << straddling << ", mean |V - lit fraction| " << mean_error << ", lit area " << lit_area);
  CHECK(straddling >= 8);
  // Eight rays resolve a fraction to an eighth, and their placement adds about as much.
  CHECK(mean_error < 0.125);
  CHECK(lit_area == Approx(0.55).epsilon(0.01));  // the closed form: the integral of 0.4 + 0.3 y over [0, 1]
  // The paper's single ray gives a straddling sample all or nothing.
  double single_error = 0.0, single_area = 0.0;
  coverage_error(1, single_error, single_area);
  INFO("one ray: mean |V - lit fraction| " << single_error);
  CHECK(single_error > 2.0 * mean_error);
}

TEST_CASE("render: the compactor keeps irradiance above the threshold and counts ASL overflow", "[render]") {
  hls::Stream<hls::IrradianceSample<float>> in("irradiance");
  for (int i = 0; i < 10; ++i) in.write({{float(i), 0, 0}, {float(i), 0.0f, 0.0f}, 2.0f});
  std::vector<hls::AslEntry<float>> asl;
  const hls::CompactorCounts counts = hls::compactor(in, 10, 3.0f, asl, 4, hls::CompactorFormats{});
  CHECK(counts.below_threshold == 4);  // E = 0, 1, 2, 3 are not above 3
  CHECK(counts.kept == 4);
  CHECK(counts.overflow == 2);
  REQUIRE(asl.size() == 4);
  CHECK(asl[0].position.x == 4.0f);      // stream order: the first survivors are kept
  CHECK(asl[0].flux.r == 4.0f * 2.0f);   // E * area
}

TEST_CASE("render: light from behind a surface does not enter it", "[render]") {
  hls::Stream<hls::StlEntry<float>> stl("stl");
  hls::Stream<float> coverage("coverage");
  stl.write({{0, 0, 0}, {0, 0, 1}, 1.0f});
  coverage.write(1.0f);
  const hls::SamplerConfig<float> config = sampler_with({{false, {0, 0, -1}, 1.0f, {1, 1, 1}}}, 0.04f);
  hls::Stream<hls::IrradianceSample<float>> out("irradiance");
  hls::sampler(stl, coverage, out, 1, config);
  CHECK(hls::max_channel(out.read().irradiance) == 0.0f);
}

TEST_CASE("render: a point light's irradiance falls off as 1/d^2", "[render]") {
  auto irradiance_at_distance = [](float d) {
    hls::Stream<hls::StlEntry<float>> stl("stl");
    hls::Stream<float> coverage("coverage");
    stl.write({{0, 0, 0}, {0, 0, 1}, 1.0f});
    coverage.write(1.0f);
    // Reference distance 1: the intensity is the irradiance at unit distance.
    const hls::SamplerConfig<float> config = sampler_with({{true, {0, 0, d}, 1.0f, {1, 1, 1}}}, 0.0f);
    hls::Stream<hls::IrradianceSample<float>> out("irradiance");
    hls::sampler(stl, coverage, out, 1, config);
    return out.read().irradiance.r;
  };
  CHECK(irradiance_at_distance(2.0f) == Approx(0.25f));
  CHECK(irradiance_at_distance(4.0f) == Approx(irradiance_at_distance(2.0f) / 4.0f));
}
