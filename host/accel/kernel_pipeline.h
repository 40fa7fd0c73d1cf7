// Drives the HLS kernels over a frame: the host side of the hardware pipeline.
//   pass 1: STL entries + light coverage -> sampler -> compactor -> ASL (a RAM)
//   pass 2: pixel records -> accumulator lanes (ASL, Rd ROM) -> L_sss
// Templated over the kernels' number type: float ("float" mode) or hls::Fixed ("fixed" mode).
// The host normalises what it sends (PipelineRegisters) so that the kernels' ranges do not depend on
// the scene's units, and scales the kernels' output back to radiance.
#pragma once

#include "hls/kernels/accumulator.h"
#include "hls/kernels/compactor.h"
#include "hls/kernels/rd_rom.h"
#include "hls/kernels/sampler.h"
#include "hls/pipeline/schedule.h"
#include "host/physics/dipole.h"
#include "host/scene/frame.h"
#include "host/support/parallel.h"
#include "host/accel/simd_accumulator.h"
#include "host/accel/traced_accumulator.h"

#include <chrono>
#include <numbers>
#include <optional>
#include <string>

namespace sss {

// The registers a host programs into the pipeline for one frame, in double.
struct PipelineRegisters {
  glm::dvec3 center{0.0};
  double half_extent = 1.0;       // scene units per normalised unit of position
  double length_mm = 1.0;         // millimetres per normalised unit of position
  double irradiance_scale = 1.0;  // the largest irradiance any sample can receive: E = scale * E'
  double mean_area_mm2 = 1.0;     // area = mean * area'
  std::array<double, 3> table_scale{1.0, 1.0, 1.0};  // Rd * mean area = table_scale * word
  double radiance_scale = 1.0;    // L_sss = radiance_scale * L'
  double reflectance_bound = 1.0; // the largest total diffuse reflectance of the three channels
};

// The kernel's L' back to radiance (a float, as float mode computes it): the same conversion for
// the C-simulation's words and the RTL's.
template <class Num>
float radiance_from_kernel(const Num& kernel_value, double radiance_scale) {
  return static_cast<float>(static_cast<float>(kernel_value) * radiance_scale);
}

PipelineRegisters pipeline_registers(const PreparedFrame& frame, const SampleSet& samples, const RdTable& table,
                           const hls::Format& entry_format);

// Everything the host prepares for pass 1 and pass 2 of a frame: the STL with its light coverage
// words, the Rd table's words and the registers.
struct PipelineInputs {
  SampledSurface surface;
  RdTable table;
  PipelineRegisters registers;
  // What building them took: the STL (samples, areas, relaxation: once per mesh and sampling
  // settings) and the Rd table (once per material and table design).
  double stl_ms = 0.0, rd_table_ms = 0.0;
};
PipelineInputs pipeline_inputs(const PreparedFrame& frame, const hls::KernelFormats& formats);

// The counts of a frame that the cycle model needs (hls/pipeline/schedule.h), from pass 1 of the
// fixed-point pipeline: STL entries, ASL entries kept, visible pixels.
hls::pipeline::FrameCounts fixed_point_frame_counts(const PreparedFrame& frame, const hls::KernelFormats& formats);

// The Rd table range for a scene: the configured one, or the radius that keeps 99.9 % of the
// diffuse reflectance in every channel, capped by the object's bounding-box diagonal (no two
// surface points are farther apart, so the cap loses nothing).
double table_range_mm(const Scene& scene, const Mesh& mesh);

// sqrt of the samples' mean area (the surface's area over their count), in mm: known once they
// are picked, before their areas are measured.
double mean_sample_spacing_mm(const Scene& scene, const SampleSet& samples);

// The ripple a footprint may leave (host/physics/dipole.h footprint_sigma_for_spacing).
constexpr double kFootprintRipple = 0.01;
// The near field's radius over the footprint's sigma, measured (docs/accuracy.md, before the STL
// areas kept to one side of a fold): bunny p99 of the SSS term 6.9 % at 1 (7.2 % with E(x_out)
// alone for the whole near field), 6.2 % at 1.5, 6.1 % at 2, 7.6 % at 2.5, where surface the
// camera does not see (the back of the ear) counts; the slabs' edges, where the surface ends within
// R and the window counts it as present, p99 15 % at 1.5 and 20 % at 2. On the default scene at
// STL 256 (sigma a large part of the object) 1 is better (docs/tradeoffs.md).
constexpr double kNearRadiusPerSigma = 1.5;

// The footprint's sigma for a frame's samples at their mean spacing, in mm; 0 for point samples.
double footprint_sigma_mm(const Scene& scene, const SampleSet& samples);

// Rd evaluated directly instead of read from the table (float only), with the same lookup(r^2)
// and the same normalisation as the ROM's words.
struct AnalyticRd {
  std::array<DipoleChannel, 3> channels;
  double length_mm;
  std::array<double, 3> word_per_rd;  // mean area / table scale
  hls::Rgb<float> lookup(float distance2) const {
    const float r_mm = std::sqrt(distance2) * static_cast<float>(length_mm);
    hls::Rgb<float> value;
    for (int c = 0; c < 3; ++c) value[c] = dipole_rd(channels[c], r_mm) * static_cast<float>(word_per_rd[c]);
    return value;
  }
};

enum class RdEvaluation { Table, Analytic };

// What fixed mode needs beyond float: formats and lanes from a precision profile.
struct PipelineSetup {
  hls::KernelFormats formats;
  int lanes = 1;
  int slots = 1;  // the C-simulation walks the top's order for any slots (hls/pipeline/schedule.h)
  RdEvaluation rd_evaluation = RdEvaluation::Table;
  // Float mode with the table: pass 2 on SIMD registers (host/accel/simd_accumulator.h, the same
  // bits); false runs hls::accumulator<float> a pixel at a time.
  bool simd = true;
  std::string golden_vectors_dir;  // fixed mode: dump every kernel's streams here (host/accel/golden_vectors.h)
  const std::vector<PixelHit>* output_points = nullptr;  // what pass 2 evaluates; null: every visible pixel
};

// The streams of one frame, for the golden-vector dump (defined for hls::Fixed only).
template <class Num>
struct FixedPointStreams {
  const std::vector<hls::StlEntry<Num>>& stl;
  const std::vector<Num>& coverage;  // entry-major, every light
  int lights;
  const std::vector<hls::IrradianceSample<Num>>& irradiance;
  const std::vector<hls::AslEntry<Num>>& asl;
  const hls::RdRom<Num>& rom;
  const std::vector<hls::PixelRecord<Num>>& pixels;
  const std::vector<hls::Rgb<Num>>& radiance;
  const hls::KernelFormats& formats;
};
void dump_golden_vectors(const std::string& dir, const FixedPointStreams<hls::Fixed>& streams, const nlohmann::json& notes);

template <class Num>
hls::Vec3<Num> to_kernel(glm::dvec3 v, const hls::Format& format) {
  return {hls::constant<Num>(v.x, format), hls::constant<Num>(v.y, format), hls::constant<Num>(v.z, format)};
}

// A point light in the kernels' normalised units, and d_ref, its distance to the object's centre.
struct NormalisedPointLight {
  glm::dvec3 position;
  double reference_distance;
};
inline NormalisedPointLight normalised_point_light(const Light& light, const PipelineRegisters& k) {
  const glm::dvec3 position = (glm::dvec3(light.position) - k.center) / k.half_extent;
  return {position, std::max(glm::length(position), 1e-6)};
}

template <class Num>
hls::SamplerConfig<Num> sampler_config(const Scene& scene, const PipelineRegisters& k, const hls::SamplerFormats& f) {
  hls::SamplerConfig<Num> config;
  config.formats = f;
  config.one_minus_f0 = hls::constant<Num>(1.0 - hls::schlick_f0(scene.material.eta), f.fresnel);
  config.rsqrt_seeds = hls::make_rsqrt_seed_rom<Num>(f.rsqrt);
  for (const Light& light : scene.lights) {
    hls::SamplerLight<Num> l;
    l.is_point = light.type == Light::Type::Point;
    double intensity_scale = 1.0 / k.irradiance_scale;
    if (l.is_point) {
      const auto [position, reference] = normalised_point_light(light, k);
      l.direction_or_position = to_kernel<Num>(position, f.light_position);
      l.reference_distance = hls::constant<Num>(reference, f.light_position);
      // E = I / d_mm^2 = I / d_ref_mm^2 * (d_ref / d)^2: the kernel computes the ratio.
      intensity_scale /= (reference * k.length_mm) * (reference * k.length_mm);
    } else {
      l.direction_or_position = to_kernel<Num>(-glm::dvec3(light.direction), f.normal);
      l.reference_distance = hls::constant<Num>(1.0, f.light_position);
    }
    for (int c = 0; c < 3; ++c) l.intensity[c] = hls::constant<Num>(light.intensity[c] * intensity_scale, f.intensity);
    config.lights.push_back(l);
  }
  return config;
}

template <class Num>
hls::RdRom<Num> rd_rom(const RdTable& table, const PipelineRegisters& k, const hls::RdRomFormats& f) {
  hls::RdRom<Num> rom;
  rom.mapping = table.mapping;
  rom.interpolate = table.interpolate;
  rom.log_mantissa_bits = table.log_mantissa_bits;
  rom.formats = f;
  const double size = static_cast<double>(table.entries.size());
  const double r_max = table.r_max_mm / k.length_mm;  // normalised
  const double scale = table.mapping == hls::TableMapping::Radius          ? size / r_max
                       : table.mapping == hls::TableMapping::RadiusSquared ? size / (r_max * r_max)
                                                                            : 1.0 / (r_max * r_max);
  rom.address_scale = hls::constant<Num>(scale, f.address);
  using Word = hls::scalar_t<Num>;
  std::vector<hls::Rgb<Word>> words;
  for (const auto& e : table.entries) {
    hls::Rgb<Word> word;
    for (int c = 0; c < 3; ++c) word[c] = hls::constant<Word>(e[c] * k.mean_area_mm2 / k.table_scale[c], f.entry);
    words.push_back(word);
  }
  const Word zero = hls::constant<Word>(0.0, f.entry);
  rom.table = hls::Rom<hls::Rgb<Word>>(std::move(words), {zero, zero, zero});
  return rom;
}

template <class Num>
hls::AccumulatorConfig<Num> accumulator_config(const Scene& scene, const PipelineRegisters& k, const hls::AccumulatorFormats& f) {
  hls::AccumulatorConfig<Num> config;
  config.formats = f;
  config.one_minus_f0 = hls::constant<Num>(1.0 - hls::schlick_f0(scene.material.eta), f.fresnel);
  for (int c = 0; c < 3; ++c) config.channel_scale[c] = hls::constant<Num>(k.table_scale[c] / k.reflectance_bound, f.channel_scale);
  return config;
}

// Float pass 2's inputs on SIMD registers: the ASL, the ROM and the output stage's constants for
// hls::accumulator<hls::SimdFloat> (host/accel/simd_accumulator.h).
struct SimdPass2 {
  std::vector<hls::AslEntry<float>> asl;
  hls::RdRom<hls::SimdFloat> rom;
  hls::AccumulatorConfig<hls::SimdFloat> config;
  void run(const std::vector<hls::PixelRecord<float>>& records, std::size_t begin, std::size_t end,
           std::vector<hls::Rgb<float>>& out) const {
    simd_accumulate(records, begin, end, asl, rom, config, out);
  }
};
inline SimdPass2 simd_pass2(const Scene& scene, const RdTable& table, const PipelineRegisters& k, const hls::KernelFormats& formats,
                            const std::vector<hls::AslEntry<float>>& asl) {
  return {asl, rd_rom<hls::SimdFloat>(table, k, formats.rd_rom),
          accumulator_config<hls::SimdFloat>(scene, k, formats.accumulator)};
}

// The STL entries of a frame in the kernels' normalised units.
template <class Num>
std::vector<hls::StlEntry<Num>> stl_entries(const Scene& scene, const PipelineInputs& prepared, const hls::KernelFormats& formats) {
  const SampleSet& samples = prepared.surface.samples;
  const PipelineRegisters& k = prepared.registers;
  const double mm2 = scene.mm_per_unit * scene.mm_per_unit;
  std::vector<hls::StlEntry<Num>> entries;
  for (std::size_t i = 0; i < samples.positions.size(); ++i)
    entries.push_back({to_kernel<Num>((glm::dvec3(samples.positions[i]) - k.center) / k.half_extent, formats.sampler.position),
                       to_kernel<Num>(glm::dvec3(samples.normals[i]), formats.sampler.normal),
                       hls::constant<Num>(samples.areas[i] * mm2 / k.mean_area_mm2, formats.compactor.area)});
  return entries;
}

// The STL entries' coverage V of every light (entry-major), in formats.sampler.coverage.
template <class Num>
std::vector<Num> stl_coverage(const PipelineInputs& prepared, const hls::KernelFormats& formats) {
  std::vector<Num> coverage;
  for (float v : prepared.surface.coverage) coverage.push_back(hls::constant<Num>(v, formats.sampler.coverage));
  return coverage;
}

// The pixel records of a frame in the kernels' normalised units.
template <class Num>
std::vector<hls::PixelRecord<Num>> pixel_records(const std::vector<PixelHit>& hits, const PipelineRegisters& k,
                                                 const hls::AccumulatorFormats& f) {
  std::vector<hls::PixelRecord<Num>> records;
  for (const PixelHit& hit : hits)
    records.push_back({to_kernel<Num>((glm::dvec3(hit.position) - k.center) / k.half_extent, f.position),
                       hls::constant<Num>(glm::dot(hit.normal, hit.view), f.cos)});
  return records;
}

// Pass 1 of a frame: the STL entries and their coverage through the sampler and the compactor.
template <class Num>
struct Pass1 {
  std::vector<hls::StlEntry<Num>> stl;
  std::vector<Num> coverage;                        // V of every light, entry-major
  std::vector<hls::IrradianceSample<Num>> samples;  // the sampler's output (for the golden vectors)
  std::vector<hls::AslEntry<Num>> asl;
  hls::CompactorCounts counts;
};
template <class Num>
Pass1<Num> run_pass1(const Scene& scene, const PipelineInputs& prepared, const hls::KernelFormats& formats) {
  Pass1<Num> result;
  result.stl = stl_entries<Num>(scene, prepared, formats);
  result.coverage = stl_coverage<Num>(prepared, formats);
  const std::size_t n = result.stl.size();
  hls::Stream<hls::StlEntry<Num>> stl("stl");
  hls::Stream<Num> coverage("coverage");
  for (const auto& entry : result.stl) stl.write(entry);
  for (const Num& v : result.coverage) coverage.write(v);
  hls::Stream<hls::IrradianceSample<Num>> irradiance("irradiance");
  hls::sampler(stl, coverage, irradiance, n, sampler_config<Num>(scene, prepared.registers, formats.sampler));
  while (!irradiance.empty()) result.samples.push_back(irradiance.read());
  for (const auto& sample : result.samples) irradiance.write(sample);
  const Num threshold = hls::constant<Num>(scene.algorithm.threshold / prepared.registers.irradiance_scale,
                                           formats.sampler.irradiance);
  result.counts = hls::compactor(irradiance, n, threshold, result.asl, static_cast<std::size_t>(scene.algorithm.asl_capacity),
                                 formats.compactor);
  return result;
}

template <class Num>
SubsurfaceResult kernel_subsurface(const PreparedFrame& frame, const PipelineSetup& setup) {
  using clock = std::chrono::steady_clock;
  const Scene& scene = frame.scene;
  const AlgorithmParams& params = scene.algorithm;
  const hls::KernelFormats& formats = setup.formats;
  SubsurfaceResult result;

  // Pass 1.
  auto t0 = clock::now();
  const PipelineInputs prepared = pipeline_inputs(frame, formats);
  const SampledSurface& surface = prepared.surface;
  const RdTable& table = prepared.table;
  const PipelineRegisters& k = prepared.registers;
  const std::size_t n = surface.samples.positions.size();
  const Pass1<Num> pass1 = run_pass1<Num>(scene, prepared, formats);
  const std::vector<hls::AslEntry<Num>>& asl = pass1.asl;
  const hls::CompactorCounts& counts = pass1.counts;
  result.pass1_ms = std::chrono::duration<double, std::milli>(clock::now() - t0).count();
  result.stl_ms = prepared.stl_ms;
  result.rd_table_ms = prepared.rd_table_ms;
  result.pass1_per_frame_ms = result.pass1_ms - prepared.stl_ms - prepared.rd_table_ms;

  // Pass 2, the pixel stream cut into chunks, one accumulator per worker.
  t0 = clock::now();
  const hls::RdRom<Num> rom = rd_rom<Num>(table, k, formats.rd_rom);
  const hls::AccumulatorFormats& af = formats.accumulator;
  const hls::AccumulatorConfig<Num> config = accumulator_config<Num>(scene, k, af);
  const std::vector<PixelHit>& hits = setup.output_points ? *setup.output_points : frame.pixels;
  const std::vector<hls::PixelRecord<Num>> records = pixel_records<Num>(hits, k, af);
  std::vector<hls::Rgb<Num>> kernel_out(records.size());
  // Fixed mode runs the accumulator's recorded step, compiled, over batches of pixels: the same
  // bits as hls::accumulator<hls::Fixed> several times faster (host/accel/traced_accumulator.h).
  std::optional<TracedAccumulator> traced;
  if constexpr (std::is_same_v<Num, hls::Fixed>) traced.emplace(rom, config, formats.sampler.position, formats.compactor.flux);
  const bool simd = std::is_same_v<Num, float> && setup.simd && setup.rd_evaluation == RdEvaluation::Table;
  std::optional<SimdPass2> simd_work;
  if constexpr (std::is_same_v<Num, float>)
    if (simd) simd_work = simd_pass2(scene, table, k, formats, asl);
  Progress progress("pass 2", hits.size());
  parallel_for(hits.size(), 256, [&](std::size_t begin, std::size_t end) {
    if constexpr (std::is_same_v<Num, float>) {
      if (simd) {
        simd_work->run(records, begin, end, kernel_out);
        return;
      }
    }
    hls::Stream<hls::PixelRecord<Num>> pixels("pixels");
    for (std::size_t p = begin; p < end; ++p) pixels.write(records[p]);
    hls::Stream<hls::Rgb<Num>> out("l_sss");
    if constexpr (std::is_same_v<Num, float>) {
      if (setup.rd_evaluation == RdEvaluation::Analytic) {
        std::array<double, 3> word_per_rd{};
        for (int c = 0; c < 3; ++c) word_per_rd[c] = k.mean_area_mm2 / k.table_scale[c];
        const AnalyticRd analytic{dipole_channels(scene.material), k.length_mm, word_per_rd};
        hls::accumulator(pixels, out, end - begin, asl, analytic, config, {setup.lanes, setup.slots});
      } else {
        hls::accumulator(pixels, out, end - begin, asl, rom, config, {setup.lanes, setup.slots});
      }
    } else {
      traced->run(pixels, out, end - begin, asl);
    }
    for (std::size_t p = begin; p < end; ++p) kernel_out[p] = out.read();
  }, &progress);
  result.radiance.resize(hits.size());
  for (std::size_t p = 0; p < kernel_out.size(); ++p)
    for (int c = 0; c < 3; ++c) result.radiance[p][c] = radiance_from_kernel(kernel_out[p][c], k.radiance_scale);
  result.pass2_ms = std::chrono::duration<double, std::milli>(clock::now() - t0).count();
  if constexpr (std::is_same_v<Num, hls::Fixed>) {
    if (!setup.golden_vectors_dir.empty())
      dump_golden_vectors(setup.golden_vectors_dir,
                          {pass1.stl, pass1.coverage, static_cast<int>(scene.lights.size()), pass1.samples, asl, rom, records, kernel_out, formats},
                          {{"radiance_scale", k.radiance_scale}, {"asl_count", counts.kept},
                           {"asl_overflow", counts.overflow}, {"lanes", setup.lanes}});
  }

  result.stl_count = static_cast<int>(n);
  result.asl_count = static_cast<int>(counts.kept);
  result.asl_overflow = static_cast<int>(counts.overflow);
  result.virtual_points = surface.samples.virtual_points;
  result.sampling = surface.samples.strategy;
  result.grid_cells = surface.samples.grid_cells;
  result.table_size = setup.rd_evaluation == RdEvaluation::Table ? params.table_size : 0;
  result.table_range_mm = table.r_max_mm;
  result.footprint_sigma_mm = table.footprint_sigma_mm;
  // The analytic Rd of float-analytic mode is the whole of Rd, without a near field.
  result.near_field_radius_mm = setup.rd_evaluation == RdEvaluation::Table ? table.near_field_radius_mm : 0.0;
  result.mean_sample_spacing_mm = mean_sample_spacing_mm(scene, surface.samples);
  return result;
}

}  // namespace sss
