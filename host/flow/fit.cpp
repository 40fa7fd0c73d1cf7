#include "host/flow/fit.h"

#include "hls/pipeline/schedule.h"

#include "host/accel/kernel_pipeline.h"
#include "host/accel/profile.h"
#include "host/physics/reference.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>

namespace sss {
namespace {

// Bits to hold values up to `x` in an unsigned integer part (at least one).
int integer_bits(double x) { return std::max(1, static_cast<int>(std::ceil(std::log2(std::max(x, 1e-300) * 1.0001)))); }

// Fraction bits whose LSB is at most `lsb`.
int fraction_bits(double lsb) { return static_cast<int>(std::ceil(-std::log2(std::max(lsb, 1e-300)))); }

std::string printf_string(const char* format, auto... values) {
  char buffer[512];
  std::snprintf(buffer, sizeof buffer, format, values...);
  return buffer;
}

// Flux-weighted mean: the magnitude of x where the weights carry the image.
struct WeightedMean {
  double sum = 0.0, weight = 0.0;
  void add(double x, double w) { sum += x * w, weight += w; }
  double value() const { return weight > 0.0 ? sum / weight : 0.0; }
};

// The energy-weighted mean of |d ln Rd / dr| over [0, range] (mm^-1, the largest over channels):
// how fast Rd changes where its energy is, so how precisely a distance must be known.
double rd_log_slope_mm(const Material& material, double range_mm) {
  double slope = 0.0;
  for (const DipoleChannel& channel : dipole_channels(material)) {
    WeightedMean mean;
    const int steps = 4000;
    for (int i = 0; i < steps; ++i) {
      const double r = (i + 0.5) * range_mm / steps, h = 1e-4 * range_mm;
      const double rd = dipole_rd(channel, r);
      const double derivative = (std::log(dipole_rd(channel, r + h)) - std::log(dipole_rd(channel, std::max(r - h, 0.0)))) /
                                (r + h - std::max(r - h, 0.0));
      mean.add(std::abs(derivative), rd * r);
    }
    slope = std::max(slope, mean.value());
  }
  return slope;
}

}  // namespace

SceneBounds scene_bounds(const PreparedFrame& inputs, const std::vector<glm::vec3>& float_sss) {
  const Scene& scene = inputs.scene;
  const auto generic = load_profile("default");
  const PipelineInputs prepared = pipeline_inputs(inputs, generic->formats);
  const PipelineRegisters& k = prepared.registers;
  const SampleSet& samples = prepared.surface.samples;
  SceneBounds b;
  b.stl_count = static_cast<int>(samples.positions.size());
  b.lights = static_cast<int>(scene.lights.size());
  b.visible_pixels = static_cast<int>(inputs.pixels.size());
  b.length_mm = k.length_mm;

  glm::dvec3 lo(std::numeric_limits<double>::max()), hi(-std::numeric_limits<double>::max());
  for (glm::vec3 p : inputs.mesh.positions) lo = glm::min(lo, glm::dvec3(p)), hi = glm::max(hi, glm::dvec3(p));
  const glm::dvec3 extent = (hi - lo) / k.half_extent;
  b.distance2_max = glm::dot(extent, extent);
  b.extent_mm = glm::length(hi - lo) * scene.mm_per_unit;

  const std::vector<glm::dvec3> irradiance = reference_irradiance(scene, prepared.surface);
  const double mm2 = scene.mm_per_unit * scene.mm_per_unit;
  WeightedMean area, flux, light;
  for (std::size_t i = 0; i < irradiance.size(); ++i) {
    const double area_n = samples.areas[i] * mm2 / k.mean_area_mm2;
    b.area_max = std::max(b.area_max, area_n);
    const glm::dvec3 e = irradiance[i] / k.irradiance_scale;
    const double brightest = std::max(e.r, std::max(e.g, e.b));
    if (!(brightest * k.irradiance_scale > scene.algorithm.threshold)) continue;
    ++b.lit_count;
    const double flux_n = brightest * area_n;
    b.flux_max = std::max(b.flux_max, flux_n);
    b.flux_sum += flux_n;
    area.add(area_n, flux_n);
    flux.add(flux_n, flux_n);
    light.add(brightest, flux_n);
  }
  b.area_typical = area.value();
  b.flux_typical = flux.value();
  b.irradiance_typical = light.value();

  // The sampler's light constants, as the host programs them.
  for (const auto& l : sampler_config<float>(scene, k, generic->formats.sampler).lights)
    for (int c = 0; c < 3; ++c)
      if (l.intensity[c] > 0.0f) b.intensity_min = std::min(b.intensity_min, static_cast<double>(l.intensity[c]));

  // The point lights' chain (hls/kernels/sampler.h): d = p_light - x_in over every sample.
  b.point_distance_min = b.distance_ratio_min = std::numeric_limits<double>::max();
  for (const Light& light : scene.lights) {
    if (light.type != Light::Type::Point) continue;
    b.point_lights = true;
    const auto [position, reference] = normalised_point_light(light, k);
    b.light_position_max = std::max({b.light_position_max, reference, std::abs(position.x), std::abs(position.y),
                                     std::abs(position.z)});
    for (glm::vec3 x : samples.positions) {
      const double d = std::max(glm::length(position - (glm::dvec3(x) - k.center) / k.half_extent), 1e-6);
      b.point_distance_min = std::min(b.point_distance_min, d);
      b.point_distance_max = std::max(b.point_distance_max, d);
      b.distance_ratio_min = std::min(b.distance_ratio_min, reference / d);
      b.distance_ratio_max = std::max(b.distance_ratio_max, reference / d);
    }
  }

  // The output side from the float frame: L' = L / radiance_scale, B = L' / (channel scale * Ft).
  b.channel_scale_min = std::numeric_limits<double>::max(), b.channel_scale_max = 0.0;
  std::array<double, 3> channel_scale{};
  for (int c = 0; c < 3; ++c) {
    channel_scale[c] = k.table_scale[c] / k.reflectance_bound;
    b.channel_scale_min = std::min(b.channel_scale_min, channel_scale[c]);
    b.channel_scale_max = std::max(b.channel_scale_max, channel_scale[c]);
  }
  WeightedMean radiance, sum;
  for (std::size_t p = 0; p < inputs.pixels.size() && p < float_sss.size(); ++p) {
    const double ft = reference_fresnel_transmittance(scene.material.eta,
                                                      glm::dot(inputs.pixels[p].normal, inputs.pixels[p].view));
    for (int c = 0; c < 3; ++c) {
      const double l = float_sss[p][c] / k.radiance_scale;
      radiance.add(l, l);
      b.radiance_max = std::max(b.radiance_max, l);
      if (ft > 0.05) {
        const double scaled_sum = l / ft;  // B * channel scale: the output stage's intermediate
        b.radiance_max = std::max(b.radiance_max, scaled_sum);
        sum.add(scaled_sum / channel_scale[c], l);
      }
    }
  }
  b.radiance_typical = radiance.value();
  b.sum_typical = sum.value();
  return b;
}

int fitted_entry_frac(const Material& material, double range_mm, double error, int guard) {
  // The energy-weighted mean word, as a fraction of the largest (Rd(0)), in the darkest channel.
  double word = 1.0;
  for (const DipoleChannel& channel : dipole_channels(material)) {
    WeightedMean mean;
    const double peak = dipole_rd(channel, 0.0);
    for (int i = 0; i < 4000; ++i) {
      const double r = (i + 0.5) * range_mm / 4000, rd = dipole_rd(channel, r);
      mean.add(rd / peak, rd * r);
    }
    word = std::min(word, mean.value());
  }
  return fraction_bits(error * word) + guard;
}

double fitted_table_range_mm(const Material& material, int entry_frac, double extent_mm, std::vector<std::string>& log) {
  const double half_lsb = std::ldexp(0.5, -entry_frac);
  double range = 0.0;
  for (const DipoleChannel& channel : dipole_channels(material)) {
    const double peak = dipole_rd(channel, 0.0);
    double r = 1e-3;  // mm; Rd falls monotonically, so the first radius below half an LSB
    while (dipole_rd(channel, r) / peak >= half_lsb && r < extent_mm) r *= 1.01;
    range = std::max(range, r);
  }
  if (range >= extent_mm) {
    log.push_back(printf_string("table range: %.3f mm, the object's extent (Rd stays above half an entry LSB, "
                                "2^-%d, out to there)", extent_mm, entry_frac + 1));
    return extent_mm;
  }
  log.push_back(printf_string("table range: %.3f mm, where Rd falls below half an entry LSB (2^-%d of its peak) in "
                              "every channel; the object's extent is %.3f mm", range, entry_frac + 1, extent_mm));
  return range;
}

namespace {

// The point lights' chain of the sampler from the range of their distances d over the samples:
// d^2 and its 1/sqrt (hls/math.h: a seed ROM over the octaves d^2 spans, then Newton steps,
// each squaring the relative error), d_ref / d and its square, each resolved to the bound
// relative to its smallest value; every range with 10 % to spare for Newton's overshoot.
template <class Set>
void fit_point_light_chain(nlohmann::json& profile, const SceneBounds& b, double error, int guard,
                           int precision, const Set& set, std::vector<std::string>& log) {
  const double d_min = b.point_distance_min, d_max = b.point_distance_max;
  const std::string range = printf_string("d in [%.3g, %.3g] over the samples", d_min, d_max);
  set("sampler.light_position", integer_bits(std::max(b.light_position_max, 1.1 * d_max)) + 1,
      fraction_bits(error * d_min) + guard,
      printf_string("lights, d_ref and p_light - x_in up to %.3g (normalised), signed; resolved at d_min",
                    std::max(b.light_position_max, d_max)));
  set("sampler.distance2", integer_bits(1.1 * d_max * d_max), fraction_bits(error * d_min * d_min) + guard, "d^2: " + range);
  // 1/d, and the seed ROM's words over its octaves (below): up to 2 / d_min, down to 1 / (2 d_max).
  const std::string inverse_why = printf_string("1/d and the seeds in [%.3g, %.3g], resolved at the smallest", 0.5 / d_max,
                                                2.0 / d_min);
  for (const char* key : {"sampler.inv_distance", "sampler.rsqrt.estimate", "sampler.rsqrt.result"})
    set(key, integer_bits(2.0 / d_min), fraction_bits(error * 0.5 / d_max) + guard, inverse_why);
  set("sampler.rsqrt.root", integer_bits(1.1 * d_max), fraction_bits(error * d_min) + guard, "d^2 * (1/d) = d: " + range);
  set("sampler.rsqrt.unity", 2, precision + 1, "d^2 (1/d)^2 and 3/2 - it/2, near 1, signed");
  set("sampler.distance_ratio", integer_bits(1.1 * b.distance_ratio_max), fraction_bits(error * b.distance_ratio_min) + guard,
      printf_string("d_ref / d in [%.3g, %.3g]", b.distance_ratio_min, b.distance_ratio_max));
  set("sampler.falloff", integer_bits(1.1 * b.distance_ratio_max * b.distance_ratio_max),
      fraction_bits(error * b.distance_ratio_min * b.distance_ratio_min) + guard,
      printf_string("(d_ref / d)^2 in [%.3g, %.3g]; 1 for directional lights", b.distance_ratio_min * b.distance_ratio_min,
                    b.distance_ratio_max * b.distance_ratio_max));
  // The seed ROM: an octave of margin below and above d^2's range.
  nlohmann::json& rsqrt = profile["rsqrt"];
  const int mantissa_bits = rsqrt["seed_mantissa_bits"].get<int>();
  const int generic_octaves = rsqrt["octaves"].get<int>(), generic_steps = rsqrt["newton_steps"].get<int>();
  const int first_exponent = static_cast<int>(std::floor(std::log2(d_min * d_min))) - 1;
  const int octaves = static_cast<int>(std::ceil(std::log2(d_max * d_max))) + 1 - first_exponent;
  // The seed's relative error is at most half a bin's, 2^-(m + 2) in 1/sqrt; a Newton step takes
  // e to 1.5 e^2; enough steps to bring it below half the precision's LSB.
  int steps = 0;
  for (double e = std::ldexp(1.0, -(mantissa_bits + 2)); e > std::ldexp(1.0, -(precision + 1)); e = 1.5 * e * e) ++steps;
  rsqrt["first_exponent"] = first_exponent;
  rsqrt["octaves"] = octaves;
  rsqrt["newton_steps"] = steps;
  log.push_back(printf_string("rsqrt seed ROM: octaves 2^%d to 2^%d (%d, generic %d), %d Newton step(s) (generic %d): the seed's "
                              "2^-%d relative error squared per step to below 2^-%d",
                              first_exponent, first_exponent + octaves, octaves, generic_octaves, steps, generic_steps,
                              mantissa_bits + 2, precision + 1));
}

}  // namespace

nlohmann::json fitted_profile(const nlohmann::json& generic, const SceneBounds& b, const Material& material,
                              const FitSizes& sizes, double error, int guard,
                              const std::map<std::string, int>& extra_int_bits, std::vector<std::string>& log) {
  nlohmann::json profile = generic;
  nlohmann::json& formats = profile["formats"];
  // `key` gets int (with the sign for signed formats) and frac, and the reason in the log.
  auto set = [&](const std::string& key, int int_bits, int frac, const std::string& why) {
    if (const auto extra = extra_int_bits.find(key); extra != extra_int_bits.end()) int_bits += extra->second;
    frac = std::clamp(frac, 1 - int_bits, hls::kMaxFixedWidth - int_bits);
    const int generic_width = generic["formats"][key]["int"].get<int>() + generic["formats"][key]["frac"].get<int>();
    formats[key]["int"] = int_bits;
    formats[key]["frac"] = frac;
    log.push_back(printf_string("%-26s int %2d frac %2d = %2d bits (generic %2d): %s", key.c_str(), int_bits, frac,
                                int_bits + frac, generic_width, why.c_str()));
  };
  const int precision = fraction_bits(error) + guard;  // a value in [0, 1] resolved to the bound
  const double normalised_range = sizes.table_range_mm / b.length_mm;
  const double bin = normalised_range / sizes.table_size;
  const double slope = rd_log_slope_mm(material, sizes.table_range_mm) * b.length_mm;  // per normalised unit
  const int position_frac = fraction_bits(error / slope) + guard;
  const std::string position_why =
      printf_string("|x| <= 1 (normalised); Rd's log-slope where its energy is, %.3g per unit, times the LSB <= %.3g", slope,
                    error);

  set("sampler.position", 2, position_frac, position_why);
  set("accumulator.position", 2, position_frac, position_why);
  set("sampler.normal", 2, precision + 1, "unit vectors, signed; a cosine resolved to the bound");
  set("sampler.cos", 2, precision + 1, "a cosine, signed, resolved to the bound");
  set("accumulator.cos", 2, precision + 1, "a cosine, signed, resolved to the bound");
  set("sampler.fresnel", 2, precision + 1, "Schlick terms in [0, 1], signed, resolved to the bound");
  set("accumulator.fresnel", 2, precision + 1, "Schlick terms in [0, 1], signed, resolved to the bound");
  set("sampler.weight", 1, precision + 1, "Ft * cos in [0, 1]");
  const int irradiance_frac = fraction_bits(error * b.irradiance_typical) + guard;
  const std::string irradiance_why = printf_string("E' in [0, 1]; the typical lit sample's E' is %.3g", b.irradiance_typical);
  set("sampler.irradiance", 1, irradiance_frac, irradiance_why);
  set("sampler.light_term", 1, irradiance_frac, irradiance_why);
  set("sampler.intensity", 1, fraction_bits(error * b.intensity_min) + guard,
      printf_string("the dimmest light constant is %.3g of the irradiance bound", b.intensity_min));
  set("compactor.area", integer_bits(b.area_max), fraction_bits(error * b.area_typical) + guard,
      printf_string("areas up to %.3g mean areas, typically %.3g", b.area_max, b.area_typical));
  set("compactor.flux", integer_bits(b.flux_max), fraction_bits(error * b.flux_typical) + guard,
      printf_string("E' * area up to %.3g, typically %.3g", b.flux_max, b.flux_typical));

  const double radius_max = std::sqrt(b.distance2_max);
  set("accumulator.distance2", integer_bits(b.distance2_max), fraction_bits(2.0 * bin * error / slope) + guard,
      printf_string("|x_out - x_in|^2 <= %.3g in the bounding box; a distance error <= %.3g / log-slope at the first "
                    "bin (%.3g)", b.distance2_max, error, bin));
  set("rd_rom.radius", integer_bits(radius_max), position_frac, "r <= the bounding box's diagonal; as precise as positions");
  const int address_int = static_cast<int>(std::floor(std::log2(sizes.table_size))) + 1;
  set("rd_rom.address", address_int, sizes.interpolate ? precision : guard + 2,
      sizes.interpolate ? std::string("the address up to the table size, its fraction the interpolation weight")
                        : std::string("the address up to the table size (the beyond-the-table word); a few bits to round it"));
  if (sizes.interpolate) set("rd_rom.fraction", 0, precision, "the interpolation weight, resolved to the bound");
  else log.push_back("rd_rom.fraction: kept (no interpolation, so no weight in the hardware)");
  log.push_back("rd_rom.log_argument: kept (only the log_r2 mapping uses it)");
  set("rd_rom.entry", 0, sizes.entry_frac, "a word in [0, 1) of its channel's peak, resolved where Rd's energy is");

  set("accumulator.sum", integer_bits(b.flux_sum),
      fraction_bits(error * b.sum_typical / std::sqrt(std::max(b.lit_count, 1))) + guard,
      printf_string("B <= the ASL's total flux %.4g; typically %.3g per pixel, summed over %d entries whose roundings "
                    "add up as sqrt(count)", b.flux_sum, b.sum_typical, b.lit_count));
  set("accumulator.sum_out", integer_bits(b.flux_sum), fraction_bits(error * b.sum_typical) + guard,
      "B as it leaves the accumulator, resolved to the bound");
  set("accumulator.channel_scale", integer_bits(b.channel_scale_max), fraction_bits(error * b.channel_scale_min) + guard,
      printf_string("the output constants, %.3g to %.3g", b.channel_scale_min, b.channel_scale_max));
  set("accumulator.radiance", integer_bits(2.0 * b.radiance_max), fraction_bits(error * b.radiance_typical) + guard,
      printf_string("L' and B * scale up to %.3g (kept at twice that), typically %.3g", b.radiance_max, b.radiance_typical));
  if (b.point_lights) fit_point_light_chain(profile, b, error, guard, precision, set, log);
  else log.push_back("sampler.light_position, distance2, inv_distance, distance_ratio, falloff, rsqrt.*: kept (no point light)");
  log.push_back("sampler.coverage: kept (V in [0, 1] from the host; the generic eighths hold the default 8 rays exactly)");

  profile["hardware"] = {{"stl_depth", b.stl_count}, {"asl_depth", sizes.asl_depth}, {"table_depth", sizes.table_size},
                         {"max_lights", std::max(b.lights, 1)}, {"lanes", sizes.lanes}};
  return profile;
}

std::map<std::string, long> nominal_unit_latency() {
  return {{"sampler", 5},         {"compactor", 2},    {"accumulator_distance", 2}, {"rd_rom_address", 4},
          {"rd_rom_table", 2},    {"accumulator_mac", 2}, {"accumulator_output", 4}};
}

int lanes_for_frame_rate(const hls::pipeline::Description& description, const SceneBounds& b, double fps, double clock_hz,
                         const std::map<std::string, long>& unit_latency) {
  namespace pipeline = hls::pipeline;
  const std::vector<std::string> lane_units = description.units_of(pipeline::Stage::Lane);
  long lane_cycles = 0;
  for (const std::string& unit : lane_units) lane_cycles += unit_latency.at(unit);
  const int slots = pipeline::slots_for_lane_latency(static_cast<int>(lane_cycles));
  const pipeline::FrameCounts counts{b.stl_count, b.lit_count, b.visible_pixels};
  const double budget = clock_hz / fps;
  for (int lanes = 1; lanes <= 4096; ++lanes)
    if (static_cast<double>(
            pipeline::frame_cycles(pipeline::top_phases(), unit_latency, lane_units, counts, {lanes, slots}).total()) <= budget)
      return lanes;
  return -1;
}

}  // namespace sss
