// The bit-accurate kernels (hls::Fixed, default profile) against the same kernels in float, on
// random and extreme inputs. Each error bound is derived from the profile's widths; the
// derivation is written next to it.
#include "test_support.h"

#include "hls/kernels/accumulator.h"
#include "hls/kernels/compactor.h"
#include "hls/kernels/sampler.h"
#include "host/accel/kernel_pipeline.h"
#include "host/support/metrics.h"
#include "host/accel/profile.h"
#include "host/flow/fit.h"
#include "host/scene/material.h"

#include <catch2/catch.hpp>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <random>

using namespace sss;
using hls::Fixed;

namespace {

double half_lsb(const hls::Format& f) { return 0.5 * f.lsb(); }

glm::dvec3 random_unit(std::mt19937_64& rng) {
  std::normal_distribution<double> n(0.0, 1.0);
  glm::dvec3 v(n(rng), n(rng), n(rng));
  return glm::normalize(v);
}

template <class Num>
hls::SamplerConfig<Num> directional_config(const std::vector<glm::dvec3>& towards, const std::vector<double>& intensity,
                                           const hls::SamplerFormats& f) {
  hls::SamplerConfig<Num> config;
  config.formats = f;
  config.one_minus_f0 = hls::constant<Num>(1.0 - hls::schlick_f0(1.3), f.fresnel);
  config.rsqrt_seeds = hls::make_rsqrt_seed_rom<Num>(f.rsqrt);
  for (std::size_t l = 0; l < towards.size(); ++l) {
    hls::SamplerLight<Num> light;
    light.direction_or_position = to_kernel<Num>(towards[l], f.normal);
    light.reference_distance = hls::constant<Num>(1.0, f.light_position);
    for (int c = 0; c < 3; ++c) light.intensity[c] = hls::constant<Num>(intensity[l], f.intensity);
    config.lights.push_back(light);
  }
  return config;
}

}  // namespace

TEST_CASE("kernels: fixed sampler within the bound its widths imply (directional lights)", "[kernels]") {
  const auto profile = load_profile("default");
  const hls::SamplerFormats& f = profile->formats.sampler;
  // Per light:
  //   cos: N and w components each rounded by half an LSB of the normal format, so
  //        |d(N.w)| <= 2 sqrt(3) h_n (+ the product of both, negligible), then rounded: + h_cos;
  //   Ft = (1 - F0)(1 - (1 - c)^5): slope at most 5, and 5 roundings of the fresnel format each
  //        amplified by at most 5 (the fifth power's slope), plus the rounded constant: 26 h_f;
  //   weight = Ft * max(cos, 0): dFt + dcos, rounded: + h_w; times the coverage V <= 1 (eighths,
  //        exact in its format), rounded again: + h_w;
  //   term = I * weight: I <= 1 so I dweight + weight dI (dI = h_I), rounded twice: + h_t + h_E;
  //   E: the sum of terms, one rounding per light: + h_E.
  const double d_cos = 2.0 * std::sqrt(3.0) * half_lsb(f.normal) + half_lsb(f.cos);
  const double d_ft = 5.0 * d_cos + 26.0 * half_lsb(f.fresnel);
  const double d_weight = d_ft + d_cos + 2.0 * half_lsb(f.weight);
  const double d_term = d_weight + half_lsb(f.intensity) + half_lsb(f.light_term) + 2.0 * half_lsb(f.irradiance);
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> unit(-1.0, 1.0), share(0.0, 1.0);
  for (int trial = 0; trial < 2000; ++trial) {
    const int lights = 1 + trial % 3;
    std::vector<glm::dvec3> towards;
    std::vector<double> intensity;
    double total = 0.0;
    for (int l = 0; l < lights; ++l) {
      towards.push_back(random_unit(rng));
      intensity.push_back(share(rng));
      total += intensity.back();
    }
    for (double& i : intensity) i /= std::max(total, 1.0);  // the host's normalisation: E <= 1
    const glm::dvec3 x(unit(rng), unit(rng), unit(rng)), n = random_unit(rng);
    std::vector<Fixed> fixed_coverage;
    std::vector<float> float_coverage;
    for (int l = 0; l < lights; ++l) {
      const float v = static_cast<float>(rng() % 9) / 8.0f;
      fixed_coverage.push_back(hls::constant<Fixed>(v, f.coverage));
      float_coverage.push_back(v);
    }
    const auto fixed_config = directional_config<Fixed>(towards, intensity, f);
    const auto float_config = directional_config<float>(towards, intensity, f);
    const hls::Rgb<Fixed> e_fixed = hls::irradiance_at<Fixed>(
        {to_kernel<Fixed>(x, f.position), to_kernel<Fixed>(n, f.normal), Fixed()}, fixed_coverage.data(), fixed_config);
    const hls::Rgb<float> e_float = hls::irradiance_at<float>(
        {to_kernel<float>(x, f.position), to_kernel<float>(n, f.normal), 0.0f}, float_coverage.data(), float_config);
    INFO("trial " << trial);
    REQUIRE(std::abs(e_fixed.g.to_double() - e_float.g) <= lights * d_term + 1e-6);
  }
  CHECK(profile->total_saturations() == 0);
}

TEST_CASE("kernels: fixed accumulator within the bound its widths imply", "[kernels]") {
  const auto profile = load_profile("default");
  const hls::AccumulatorFormats& f = profile->formats.accumulator;
  const hls::RdRomFormats& rf = profile->formats.rd_rom;
  // A table of 256 words decaying like exp(-8 r / r_max), over r_max = 1.5 (normalised units).
  const int size = 256;
  const double r_max = 1.5;
  std::vector<double> words(size);
  for (int i = 0; i < size; ++i) words[i] = std::exp(-8.0 * (i + 0.5) / size) * rf.entry.max_value();
  auto make_rom = [&](auto zero) {
    using Num = decltype(zero);
    hls::RdRom<Num> rom;
    rom.formats = rf;
    rom.address_scale = hls::constant<Num>(size / r_max, rf.address);
    std::vector<hls::Rgb<Num>> w;
    for (double v : words) w.push_back({hls::constant<Num>(v, rf.entry), hls::constant<Num>(v, rf.entry), hls::constant<Num>(v, rf.entry)});
    const Num z = hls::constant<Num>(0.0, rf.entry);
    rom.table = hls::Rom<hls::Rgb<Num>>(w, {z, z, z});
    return rom;
  };
  const auto rom_fixed = make_rom(Fixed());
  const auto rom_float = make_rom(0.0f);
  std::mt19937_64 rng(9);
  std::uniform_real_distribution<double> unit(-1.0, 1.0), flux(0.0, 4.0);
  const int entries = 300;
  std::vector<glm::dvec3> positions;
  std::vector<double> fluxes;
  for (int i = 0; i < entries; ++i) positions.push_back({unit(rng), unit(rng), unit(rng)}), fluxes.push_back(flux(rng));
  auto make_asl = [&](auto zero) {
    using Num = decltype(zero);
    std::vector<hls::AslEntry<Num>> asl;
    for (int i = 0; i < entries; ++i) {
      const Num v = hls::constant<Num>(fluxes[i], profile->formats.compactor.flux);
      asl.push_back({to_kernel<Num>(positions[i], profile->formats.sampler.position), {v, v, v}});
    }
    return asl;
  };
  const auto asl_fixed = make_asl(Fixed());
  const auto asl_float = make_asl(0.0f);
  // Per entry: the flux word is the same value in both (both are rounded from the same double
  // to the flux format first); Rd differs by the entry's half LSB, and by a whole step between
  // neighbouring words when the distance lies within its own error of a bin edge (the two
  // paths may then pick different bins). The distance's error: positions rounded by h_pos per
  // component give |dr| <= sqrt(3) * 2 h_pos, then r^2 and r are rounded (h_d2 / (2 r), h_r), and
  // the address too (h_address of an address = that over size / r_max in r). Each sum is rounded
  // by h_sum, and the output by the sum_out, scale and radiance roundings.
  const double step = std::exp(-8.0 / size);  // ratio of neighbouring words
  const double h_pos = half_lsb(profile->formats.sampler.position);
  for (int p = 0; p < 200; ++p) {
    const glm::dvec3 x(unit(rng), unit(rng), unit(rng));
    hls::Rgb<Fixed> b_fixed{hls::constant<Fixed>(0.0, f.sum), hls::constant<Fixed>(0.0, f.sum), hls::constant<Fixed>(0.0, f.sum)};
    hls::Rgb<float> b_float{0.0f, 0.0f, 0.0f};
    const auto x_fixed = to_kernel<Fixed>(x, f.position);
    const auto x_float = to_kernel<float>(x, f.position);
    double bound = 0.0;
    for (int i = 0; i < entries; ++i) {
      hls::accumulate(b_fixed, x_fixed, asl_fixed[i], rom_fixed, f);
      hls::accumulate(b_float, x_float, asl_float[i], rom_float, f);
      const double r = glm::length(x - positions[i]);
      const double dr = std::sqrt(3.0) * 2.0 * h_pos + half_lsb(f.distance2) / std::max(r, 1e-3) + half_lsb(rf.radius) +
                        half_lsb(rf.address) * r_max / size;
      const double address = r * size / r_max;
      const double slack = dr * size / r_max;
      const bool near_edge = std::abs(address - std::round(address)) <= slack + 1e-9;
      const int bin = std::min(static_cast<int>(address), size - 1);
      const double word = r < r_max ? words[bin] : 0.0;
      bound += fluxes[i] * (half_lsb(rf.entry) + (near_edge ? word * (1.0 / step - 1.0) + half_lsb(rf.entry) : 0.0)) +
               half_lsb(f.sum);
    }
    INFO("pixel " << p);
    REQUIRE(std::abs(b_fixed.r.to_double() - b_float.r) <= bound + 1e-5 * std::abs(b_float.r));  // + float's own rounding
  }
}

TEST_CASE("kernels: distances beyond the table contribute zero; an empty ASL gives zero", "[kernels]") {
  const auto profile = load_profile("default");
  const hls::RdRomFormats& rf = profile->formats.rd_rom;
  hls::RdRom<Fixed> rom;
  rom.formats = rf;
  rom.address_scale = hls::constant<Fixed>(16.0 / 0.5, rf.address);  // 16 words over r < 0.5
  const Fixed one = hls::constant<Fixed>(0.5, rf.entry);
  rom.table = hls::Rom<hls::Rgb<Fixed>>(std::vector<hls::Rgb<Fixed>>(16, {one, one, one}),
                                         {hls::constant<Fixed>(0.0, rf.entry), hls::constant<Fixed>(0.0, rf.entry),
                                          hls::constant<Fixed>(0.0, rf.entry)});
  const hls::Format& d2 = profile->formats.accumulator.distance2;
  CHECK(rom.lookup(hls::constant<Fixed>(0.49 * 0.49, d2)).r.to_double() == 0.5);
  CHECK(rom.lookup(hls::constant<Fixed>(0.5 * 0.5, d2)).r.to_double() == 0.0);
  CHECK(rom.lookup(hls::constant<Fixed>(11.9, d2)).g.to_double() == 0.0);
  for (hls::TableMapping mapping : {hls::TableMapping::RadiusSquared, hls::TableMapping::LogRadiusSquared}) {
    rom.mapping = mapping;
    rom.log_mantissa_bits = 2;
    rom.address_scale = hls::constant<Fixed>(mapping == hls::TableMapping::RadiusSquared ? 16.0 / 0.25 : 1.0 / 0.25, rf.address);
    CHECK(rom.lookup(hls::constant<Fixed>(0.26, d2)).b.to_double() == 0.0);
    CHECK(rom.lookup(hls::constant<Fixed>(0.2, d2)).b.to_double() == 0.5);
  }

  hls::AccumulatorConfig<Fixed> config;
  config.formats = profile->formats.accumulator;
  config.one_minus_f0 = hls::constant<Fixed>(0.98, config.formats.fresnel);
  config.channel_scale = {hls::constant<Fixed>(1.0, config.formats.channel_scale), hls::constant<Fixed>(1.0, config.formats.channel_scale),
                          hls::constant<Fixed>(1.0, config.formats.channel_scale)};
  hls::Stream<hls::PixelRecord<Fixed>> pixels("pixels");
  pixels.write({to_kernel<Fixed>(glm::dvec3(0.0), config.formats.position), hls::constant<Fixed>(1.0, config.formats.cos)});
  hls::Stream<hls::Rgb<Fixed>> out("out");
  hls::accumulator(pixels, out, 1, std::vector<hls::AslEntry<Fixed>>{}, rom, config, {4, 1});
  CHECK(out.read().r.raw() == 0);
}

TEST_CASE("kernels: irradiance beyond the format saturates, is counted, and never wraps", "[kernels]") {
  const auto profile = load_profile("default");
  hls::SamplerFormats f = profile->formats.sampler;
  // Sixteen lights at normal incidence with intensity 0.9 each: E = 14.4 in a [0, 2) format.
  std::vector<glm::dvec3> towards(16, glm::dvec3(0, 0, 1));
  std::vector<double> intensity(16, 0.9);
  const auto config = directional_config<Fixed>(towards, intensity, f);
  const std::vector<Fixed> coverage(16, hls::constant<Fixed>(1.0, f.coverage));
  const hls::Rgb<Fixed> e = hls::irradiance_at<Fixed>(
      {to_kernel<Fixed>(glm::dvec3(0.0), f.position), to_kernel<Fixed>(glm::dvec3(0, 0, 1), f.normal), Fixed()},
      coverage.data(), config);
  CHECK(e.r.to_double() == f.irradiance.max_value());  // saturated at the top, not wrapped to a small value
  const nlohmann::json report = profile->saturation_report();
  CHECK(report["sampler"]["signals"]["irradiance"].get<int>() > 0);
}

TEST_CASE("kernels: ASL overflow in fixed point is counted and the first survivors are kept", "[kernels]") {
  const auto profile = load_profile("default");
  const hls::Format& e = profile->formats.sampler.irradiance;
  hls::Stream<hls::IrradianceSample<Fixed>> in("irradiance");
  for (int i = 0; i < 20; ++i) {
    const Fixed v = hls::constant<Fixed>(i / 20.0, e);
    in.write({to_kernel<Fixed>(glm::dvec3(i * 0.01, 0, 0), profile->formats.sampler.position), {v, v, v},
              hls::constant<Fixed>(1.0, profile->formats.compactor.area)});
  }
  std::vector<hls::AslEntry<Fixed>> asl;
  const auto counts = hls::compactor(in, 20, hls::constant<Fixed>(0.5, e), asl, 5, profile->formats.compactor);
  CHECK(counts.below_threshold == 11);  // 0/20 .. 10/20 are not above 0.5
  CHECK(counts.kept == 5);
  CHECK(counts.overflow == 4);
  CHECK(asl.front().flux.r.to_double() == Approx(11 / 20.0).margin(e.lsb()));
}

TEST_CASE("kernels: fixed mode renders within 55 dB of float and gives the same bits on every run and thread count",
          "[kernels]") {
  auto profile = load_profile("default");
  const Scene scene = test::edited_scene("default", [](nlohmann::json& root) {
    root["camera"]["width"] = 64;
    root["camera"]["height"] = 64;
  });
  const PreparedFrame inputs = prepare_frame(scene);
  setenv("SSS_THREADS", "1", 1);
  const RenderedFrame one = render_frame(inputs, Mode::Fixed, profile.get());
  setenv("SSS_THREADS", "2", 1);
  const RenderedFrame two = render_frame(inputs, Mode::Fixed, profile.get());
  unsetenv("SSS_THREADS");
  CHECK(one.subsurface.pixels == two.subsurface.pixels);
  const RenderedFrame floating = render_frame(inputs, Mode::Float);
  CHECK(image_error(one.subsurface, floating.subsurface).psnr_db > 55.0);
  CHECK(profile->total_saturations() == 0);
}

TEST_CASE("kernels: a scene larger than the profile's hardware is refused", "[kernels]") {
  const auto profile = load_profile("default");
  const Scene scene = test::edited_scene("default", [](nlohmann::json& root) { root["algorithm"]["asl_capacity"] = 4096; });
  REQUIRE_THROWS_WITH(check_scene_fits(scene, *profile), Catch::Contains("ASL of 4096"));
  REQUIRE_THROWS_WITH(load_profile("no_such_profile"), Catch::Contains("no such precision profile"));
}

TEST_CASE("kernels: a point light's irradiance through the chain `sss fit` sizes stays within its bound", "[kernels]") {
  // A light at about 4 normalised units from samples in the unit cube, each facing it within
  // 78 degrees: the closed form E = I (d_ref / d)^2 Ft(cos) cos in double against the sampler
  // in the widths fit_point_light_chain derives for those distances at a 3 % bound (the guard
  // bits the bunny's fit ends with). Each of its quantities is resolved to the bound over 2^6 at
  // its smallest value, so a dozen roundings stay well inside 3 %.
  constexpr double kBound = 0.03;
  const glm::dvec3 light(-3.0, 2.5, 1.25);
  const double reference = glm::length(light);
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> unit(-1.0, 1.0), lean(0.2, 1.0);
  std::vector<glm::dvec3> points, normals;
  SceneBounds bounds;
  bounds.point_lights = true;
  bounds.light_position_max = std::max(reference, 3.0);
  bounds.point_distance_min = bounds.distance_ratio_min = 1e30;
  for (int i = 0; i < 4000; ++i) {
    const glm::dvec3 x(unit(rng), unit(rng), unit(rng));
    const glm::dvec3 towards = glm::normalize(light - x);
    // A normal at a random angle to the light, cos in [0.2, 1].
    const glm::dvec3 side = glm::normalize(glm::cross(towards, random_unit(rng)));
    const double c = lean(rng);
    points.push_back(x);
    normals.push_back(c * towards + std::sqrt(1.0 - c * c) * side);
    const double d = glm::length(light - x);
    bounds.point_distance_min = std::min(bounds.point_distance_min, d);
    bounds.point_distance_max = std::max(bounds.point_distance_max, d);
    bounds.distance_ratio_min = std::min(bounds.distance_ratio_min, reference / d);
    bounds.distance_ratio_max = std::max(bounds.distance_ratio_max, reference / d);
  }
  bounds.stl_count = bounds.lit_count = 4000, bounds.lights = 1, bounds.distance2_max = 12.0;
  bounds.area_max = 4.0, bounds.area_typical = 1.0, bounds.irradiance_typical = 0.3;
  bounds.flux_max = 4.0, bounds.flux_typical = 0.3, bounds.flux_sum = 1000.0, bounds.intensity_min = 0.5;
  bounds.sum_typical = 10.0, bounds.radiance_typical = 0.1, bounds.radiance_max = 1.0;
  bounds.length_mm = 11.6;  // the bunny's: positions resolved for skim milk's Rd over its table
  FitSizes sizes;
  sizes.table_range_mm = 17.0;
  std::vector<std::string> log;
  const nlohmann::json generic = nlohmann::json::parse(load_profile("default")->source_text);
  const nlohmann::json fitted = fitted_profile(generic, bounds, material_preset("skimmilk"), sizes, kBound, 6, {}, log);
  const std::string path = (std::filesystem::temp_directory_path() / "sss_point_chain_profile.json").string();
  { std::ofstream(path) << fitted.dump(); }
  const auto profile = load_profile(path);
  std::filesystem::remove(path);
  const hls::SamplerFormats& f = profile->formats.sampler;
  REQUIRE(f.distance2.width < 20);  // narrowed from the generic 32 bits: the chain was fitted

  hls::SamplerConfig<Fixed> config;
  config.formats = f;
  const double f0 = hls::schlick_f0(1.3);
  config.one_minus_f0 = hls::constant<Fixed>(1.0 - f0, f.fresnel);
  config.rsqrt_seeds = hls::make_rsqrt_seed_rom<Fixed>(f.rsqrt);
  hls::SamplerLight<Fixed> point;
  point.is_point = true;
  point.direction_or_position = to_kernel<Fixed>(light, f.light_position);
  point.reference_distance = hls::constant<Fixed>(reference, f.light_position);
  for (int c = 0; c < 3; ++c) point.intensity[c] = hls::constant<Fixed>(0.5, f.intensity);
  config.lights = {point};
  const Fixed full = hls::constant<Fixed>(1.0, f.coverage);
  double worst = 0.0;
  for (std::size_t i = 0; i < points.size(); ++i) {
    const glm::dvec3 towards = glm::normalize(light - points[i]);
    const double c = glm::dot(normals[i], towards), d = glm::length(light - points[i]);
    const double expected = 0.5 * (reference / d) * (reference / d) * (1.0 - (f0 + (1.0 - f0) * std::pow(1.0 - c, 5.0))) * c;
    const hls::Rgb<Fixed> e = hls::irradiance_at<Fixed>(
        {to_kernel<Fixed>(points[i], f.position), to_kernel<Fixed>(normals[i], f.normal), Fixed()}, &full, config);
    worst = std::max(worst, std::abs(e.g.to_double() - expected) / expected);
  }
  INFO("largest relative error " << worst);
  CHECK(worst < kBound);
  CHECK(profile->total_saturations() == 0);
}
