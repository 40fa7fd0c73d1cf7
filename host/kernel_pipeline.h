// Drives the HLS kernels over a frame: the host side of the hardware pipeline.
//   pass 1: STL entries + visibility -> sampler -> compactor -> ASL (a RAM)
//   pass 2: pixel records -> accumulator (ASL, Rd ROM) -> L_sss
// Templated over the kernels' number type; "float" mode instantiates it with float.
#pragma once

#include "hls/kernels/accumulator.h"
#include "hls/kernels/compactor.h"
#include "hls/kernels/rd_rom.h"
#include "hls/kernels/sampler.h"
#include "host/frame.h"
#include "host/parallel.h"

#include <chrono>
#include <numbers>

namespace sss {

template <class Num>
hls::Vec3<Num> to_kernel(glm::vec3 v) {
  return {Num(v.x), Num(v.y), Num(v.z)};
}

template <class Num>
hls::SamplerConfig<Num> sampler_config(const Scene& scene) {
  hls::SamplerConfig<Num> config;
  config.fresnel_f0 = Num(static_cast<float>(hls::schlick_f0(scene.material.eta)));
  // Point-light falloff is 1 / distance^2 in mm; the kernel measures distance in scene units.
  const float per_unit2 = static_cast<float>(1.0 / (scene.mm_per_unit * scene.mm_per_unit));
  for (const Light& light : scene.lights) {
    const bool point = light.type == Light::Type::Point;
    const glm::vec3 intensity = point ? light.intensity * per_unit2 : light.intensity;
    config.lights.push_back({point, to_kernel<Num>(point ? light.position : -light.direction),
                             {Num(intensity.r), Num(intensity.g), Num(intensity.b)}});
  }
  return config;
}

template <class Num>
hls::RdRom<Num> rd_rom(const RdTable& table, double mm_per_unit) {
  hls::RdRom<Num> rom;
  for (const auto& e : table.entries)
    rom.entries.push_back({Num(static_cast<float>(e[0])), Num(static_cast<float>(e[1])), Num(static_cast<float>(e[2]))});
  rom.address_scale = Num(static_cast<float>(mm_per_unit / table.spacing_mm()));
  return rom;
}

// Rd evaluated directly instead of read from the table, with the same lookup(r) as the ROM.
template <class Num>
struct AnalyticRd {
  std::array<DipoleChannel, 3> channels;
  Num mm_per_unit;
  hls::Rgb<Num> lookup(Num r) const {
    const Num r_mm = r * mm_per_unit;
    return {dipole_rd(channels[0], r_mm), dipole_rd(channels[1], r_mm), dipole_rd(channels[2], r_mm)};
  }
};

enum class RdEvaluation { Table, Analytic };

template <class Num>
SubsurfaceResult kernel_subsurface(const FrameInputs& frame, RdEvaluation rd_evaluation = RdEvaluation::Table) {
  using clock = std::chrono::steady_clock;
  const Scene& scene = frame.scene;
  const AlgorithmParams& params = scene.algorithm;
  SubsurfaceResult result;

  // Pass 1.
  auto t0 = clock::now();
  const SampledSurface surface = sample_surface(frame, build_sample_set(frame.mesh, params));
  const std::size_t n = surface.samples.positions.size();
  const double mm2 = scene.mm_per_unit * scene.mm_per_unit;
  hls::Stream<hls::StlEntry<Num>> stl("stl");
  hls::Stream<hls::VisibilityWord> visibility("visibility");
  for (std::size_t i = 0; i < n; ++i)
    stl.write({to_kernel<Num>(surface.samples.positions[i]), to_kernel<Num>(surface.samples.normals[i]),
               Num(static_cast<float>(surface.samples.areas[i] * mm2))});
  for (uint32_t word : surface.visibility) visibility.write(word);
  hls::Stream<hls::IrradianceSample<Num>> irradiance("irradiance");
  hls::sampler(stl, visibility, irradiance, n, sampler_config<Num>(scene));
  std::vector<hls::AslEntry<Num>> asl;
  const hls::CompactorCounts counts = hls::compactor(irradiance, n, Num(static_cast<float>(params.threshold)), asl,
                                                     static_cast<std::size_t>(params.asl_capacity));
  result.pass1_ms = std::chrono::duration<double, std::milli>(clock::now() - t0).count();

  // Pass 2, the pixel stream cut into chunks, one accumulator per worker.
  t0 = clock::now();
  const RdTable table = build_rd_table(scene.material, params.table_size, table_range_mm(scene, frame.mesh));
  const hls::RdRom<Num> rom = rd_rom<Num>(table, scene.mm_per_unit);
  const AnalyticRd<Num> analytic{dipole_channels(scene.material), Num(static_cast<float>(scene.mm_per_unit))};
  const hls::AccumulatorConfig<Num> config{Num(static_cast<float>(hls::schlick_f0(scene.material.eta))),
                                           Num(static_cast<float>(1.0 / std::numbers::pi))};
  result.radiance.resize(frame.pixels.size());
  Progress progress("pass 2", frame.pixels.size());
  parallel_for(frame.pixels.size(), 256, [&](std::size_t begin, std::size_t end) {
    hls::Stream<hls::PixelRecord<Num>> pixels("pixels");
    for (std::size_t p = begin; p < end; ++p) {
      const PixelHit& hit = frame.pixels[p];
      pixels.write({to_kernel<Num>(hit.position), Num(glm::dot(hit.normal, hit.view))});
    }
    hls::Stream<hls::Rgb<Num>> out("l_sss");
    if (rd_evaluation == RdEvaluation::Table) hls::accumulator(pixels, out, end - begin, asl, rom, config);
    else hls::accumulator(pixels, out, end - begin, asl, analytic, config);
    for (std::size_t p = begin; p < end; ++p) {
      const hls::Rgb<Num> l = out.read();
      result.radiance[p] = glm::vec3(static_cast<float>(l.r), static_cast<float>(l.g), static_cast<float>(l.b));
    }
  }, &progress);
  result.pass2_ms = std::chrono::duration<double, std::milli>(clock::now() - t0).count();

  result.stl_count = static_cast<int>(n);
  result.asl_count = static_cast<int>(counts.kept);
  result.asl_overflow = static_cast<int>(counts.overflow);
  result.virtual_points = surface.samples.virtual_points;
  result.sampling = surface.samples.strategy;
  result.grid_cells = surface.samples.grid_cells;
  result.table_size = rd_evaluation == RdEvaluation::Table ? params.table_size : 0;
  result.table_range_mm = table.r_max_mm;
  return result;
}

}  // namespace sss
