#include "host/accel/kernel_pipeline.h"

#include <chrono>

#include "host/accel/golden_vectors.h"

#include <algorithm>
#include <limits>
#include <utility>

namespace sss {

PipelineRegisters pipeline_registers(const PreparedFrame& frame, const SampleSet& samples, const RdTable& table,
                           const hls::Format& entry_format) {
  const Scene& scene = frame.scene;
  PipelineRegisters k;
  glm::dvec3 lo(std::numeric_limits<double>::max()), hi(-std::numeric_limits<double>::max());
  for (glm::vec3 p : frame.mesh.positions) lo = glm::min(lo, glm::dvec3(p)), hi = glm::max(hi, glm::dvec3(p));
  k.center = 0.5 * (lo + hi);
  const glm::dvec3 extent = hi - lo;
  k.half_extent = std::max(0.5 * std::max(extent.x, std::max(extent.y, extent.z)), 1e-30);
  k.length_mm = k.half_extent * scene.mm_per_unit;

  // No sample can receive more than the sum over lights of the brightest channel, at normal
  // incidence, at the light's distance from the nearest sample.
  double bound = 0.0;
  for (const Light& light : scene.lights) {
    const double brightest = std::max(light.intensity.r, std::max(light.intensity.g, light.intensity.b));
    if (light.type == Light::Type::Directional) {
      bound += brightest;
      continue;
    }
    double nearest = std::numeric_limits<double>::max();
    for (glm::vec3 p : samples.positions) nearest = std::min(nearest, glm::length(glm::dvec3(light.position) - glm::dvec3(p)));
    const double nearest_mm = std::max(nearest * scene.mm_per_unit, 1e-6 * k.length_mm);
    bound += brightest / (nearest_mm * nearest_mm);
  }
  k.irradiance_scale = bound > 0.0 ? bound : 1.0;

  double total_area = 0.0;
  for (double a : samples.areas) total_area += a;
  k.mean_area_mm2 = std::max(total_area * scene.mm_per_unit * scene.mm_per_unit / std::max<std::size_t>(samples.areas.size(), 1),
                             1e-300);

  // Each channel's table words span [0, the entry format's largest value].
  for (int c = 0; c < 3; ++c) {
    double largest = 0.0;
    for (const auto& e : table.entries) largest = std::max(largest, e[c] * k.mean_area_mm2);
    k.table_scale[c] = largest > 0.0 ? largest / entry_format.max_value() : 1.0;
  }
  double reflectance = 0.0;
  for (const DipoleChannel& channel : dipole_channels(scene.material))
    reflectance = std::max(reflectance, dipole_reflectance_within(channel, table.r_max_mm));
  k.reflectance_bound = reflectance > 0.0 ? reflectance : 1.0;
  // L_sss = E_scale * table_scale / pi * Ft * B' and the kernel outputs
  // L' = B' * (table_scale / reflectance_bound) * Ft, so L' <= about 1 on any surface.
  k.radiance_scale = k.irradiance_scale * k.reflectance_bound / std::numbers::pi;
  return k;
}

double table_range_mm(const Scene& scene, const Mesh& mesh) {
  if (scene.algorithm.table_range_mm > 0.0) return scene.algorithm.table_range_mm;
  const BoundingBox box = bounding_box(mesh.positions);
  const double extent_mm = glm::length(box.hi - box.lo) * scene.mm_per_unit;
  const double energy_mm = dipole_energy_radius(scene.material, 0.999);
  return std::max(std::min(energy_mm, extent_mm), 1e-9);
}

double mean_sample_spacing_mm(const Scene& scene, const SampleSet& samples) {
  const std::size_t count = samples.positions.size();
  return count == 0 ? 0.0 : std::sqrt(samples.surface_area / static_cast<double>(count)) * scene.mm_per_unit;
}

double footprint_sigma_mm(const Scene& scene, const SampleSet& samples) {
  if (scene.algorithm.footprint == SampleFootprint::Point) return 0.0;
  return footprint_sigma_for_spacing(scene.material, mean_sample_spacing_mm(scene, samples), kFootprintRipple);
}

PipelineInputs pipeline_inputs(const PreparedFrame& frame, const hls::KernelFormats& formats) {
  const AlgorithmParams& params = frame.scene.algorithm;
  using clock = std::chrono::steady_clock;
  const auto ms_since = [](clock::time_point t) { return std::chrono::duration<double, std::milli>(clock::now() - t).count(); };
  PipelineInputs prepared;
  auto t0 = clock::now();
  PickedSamples picked = pick_samples(frame.mesh, params);
  prepared.stl_ms = ms_since(t0);
  // The table needs only the samples' spacing, known once they are picked: its entries are left to
  // the worker threads' idle time while the areas are measured and the coverage rays traced (on
  // the bunny the table's 2.5 ms fell to about 0.5).
  t0 = clock::now();
  const double sigma = footprint_sigma_mm(frame.scene, picked.set);
  // The detail below the near field's radius is the pixels' own (host/physics/near_field.h).
  const double near_radius = params.near_field == NearField::Pixel ? kNearRadiusPerSigma * sigma : 0.0;
  RdTableBuild table(frame.scene.material, params.table_size, table_range_mm(frame.scene, frame.mesh), params.table_mapping,
                     params.table_interpolation, log_mantissa_bits(params), sigma, near_radius);
  prepared.rd_table_ms = ms_since(t0);
  t0 = clock::now();
  SampleSet samples = measure_sample_areas(frame.mesh, std::move(picked), params.relaxation_steps, params.coverage_rays);
  prepared.stl_ms += ms_since(t0);
  prepared.surface = sample_surface(frame, std::move(samples));
  t0 = clock::now();
  prepared.table = table.take();
  prepared.rd_table_ms += ms_since(t0);
  prepared.registers = pipeline_registers(frame, prepared.surface.samples, prepared.table, formats.rd_rom.entry);
  return prepared;
}

hls::pipeline::FrameCounts fixed_point_frame_counts(const PreparedFrame& frame, const hls::KernelFormats& formats) {
  const PipelineInputs prepared = pipeline_inputs(frame, formats);
  const Pass1<hls::Fixed> pass1 = run_pass1<hls::Fixed>(frame.scene, prepared, formats);
  return {static_cast<long>(pass1.stl.size()), static_cast<long>(pass1.counts.kept), static_cast<long>(frame.pixels.size())};
}

void dump_golden_vectors(const std::string& dir, const FixedPointStreams<hls::Fixed>& s, const nlohmann::json& notes) {
  using hls::Fixed;
  const hls::KernelFormats& f = s.formats;
  const hls::pipeline::Description d = hls::pipeline::describe_pipeline(f, {s.lights, s.rom.table.words().size(), s.rom.interpolate});
  VectorSetWriter dump(dir);
  auto write = [&](const std::string& name, const std::vector<hls::pipeline::Field>& fields,
                   const std::vector<std::vector<Fixed>>& rows) { dump.write_stream(name, fixed_point_stream(fields, rows, dir + ": " + name)); };
  auto rows = [&](const auto& records) {
    std::vector<std::vector<Fixed>> out;
    for (const auto& r : records) out.push_back(hls::field_values<Fixed>(r, f));
    return out;
  };
  auto rgb_rows = [](std::span<const hls::Rgb<Fixed>> colours) {
    std::vector<std::vector<Fixed>> out;
    for (const auto& c : colours) out.push_back({c.r, c.g, c.b});
    return out;
  };
  // The STL record as the top level takes it: the entry's fields, then the coverage of every light.
  std::vector<std::vector<Fixed>> stl = rows(s.stl);
  const std::size_t lights = static_cast<std::size_t>(s.lights);
  for (std::size_t i = 0; i < stl.size(); ++i)
    for (std::size_t l = 0; l < lights; ++l) stl[i].push_back(s.coverage[i * lights + l]);
  write("sampler_in", d.record("stl").fields, stl);
  write("sampler_out", d.record("irradiance").fields, rows(s.irradiance));
  write("compactor_out", d.record("asl").fields, rows(s.asl));
  write("rd_rom_table", d.unit("rd_rom_table").outputs, rgb_rows(s.rom.table.words()));
  // Rd ROM lookups: the distances of the first pixels to every ASL entry, and the words read.
  std::vector<std::vector<Fixed>> rd_in;
  std::vector<hls::Rgb<Fixed>> rd_out;
  for (std::size_t p = 0; p < std::min<std::size_t>(s.pixels.size(), 16); ++p)
    for (const auto& entry : s.asl) {
      const Fixed distance2 = hls::distance_squared(s.pixels[p].position, entry.position, f.accumulator);
      rd_in.push_back({distance2});
      rd_out.push_back(s.rom.lookup(distance2));
    }
  write("rd_rom_in", d.unit("rd_rom_address").inputs, rd_in);
  write("rd_rom_out", d.unit("rd_rom_table").outputs, rgb_rows(rd_out));
  write("accumulator_in", d.record("pixel").fields, rows(s.pixels));
  write("accumulator_out", d.record("l_sss").fields, rgb_rows(s.radiance));
  for (auto it = notes.begin(); it != notes.end(); ++it) dump.note(it.key(), it.value());
  dump.finish();
}

}  // namespace sss
