#include "host/cli/bench_anchors.h"

#include "host/accel/kernel_pipeline.h"
#include "host/support/parallel.h"

#include <algorithm>
#include <bit>
#include <chrono>
#include <cmath>
#include <functional>
#include <stdexcept>

namespace sss {

namespace {

double best_ms(int repeats, const std::function<void()>& work) {
  double best = INFINITY;
  for (int i = 0; i < repeats; ++i) {
    const auto start = std::chrono::steady_clock::now();
    work();
    best = std::min(best, std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count());
  }
  return best;
}

struct Pass2Work {
  std::vector<hls::PixelRecord<float>> pixels;
  std::vector<hls::AslEntry<float>> asl;
  hls::RdRom<float> rom;
  hls::AccumulatorConfig<float> config;
};

// B of every pixel, a pixel at a time over the ASL entries in order: plain C++ over the records.
void scalar_loop(const Pass2Work& w, std::vector<hls::Rgb<float>>& sums) {
  const std::span<const hls::Rgb<float>> table = w.rom.table.words();
  const float scale = w.rom.address_scale;
  const float size = static_cast<float>(table.size());
  parallel_for(w.pixels.size(), 256, [&](std::size_t begin, std::size_t end) {
    for (std::size_t p = begin; p < end; ++p) {
      float r = 0.0f, g = 0.0f, b = 0.0f;
      const hls::Vec3<float>& x = w.pixels[p].position;
      for (const hls::AslEntry<float>& e : w.asl) {
        const float dx = x.x - e.position.x, dy = x.y - e.position.y, dz = x.z - e.position.z;
        const float d2 = dx * dx + dy * dy + dz * dz;
        const float a = (d2 > 0.0f ? std::sqrt(d2) : 0.0f) * scale;
        if (!(a >= 0.0f) || a >= size) continue;
        const hls::Rgb<float>& rd = table[static_cast<uint32_t>(a)];
        r = r + e.flux.r * rd.r, g = g + e.flux.g * rd.g, b = b + e.flux.b * rd.b;
      }
      sums[p] = {r, g, b};
    }
  });
}

// The same sums from structure-of-arrays data, entries outside and a block of pixels inside, so
// that the compiler vectorises the inner loop over pixels (no reassociation of a sum is needed)
// with gathers from a table padded by a zero word.
void soa_loop(const Pass2Work& w, std::vector<hls::Rgb<float>>& sums) {
  const std::span<const hls::Rgb<float>> words = w.rom.table.words();
  const int size = static_cast<int>(words.size());
  std::vector<float> table_r(size + 1, 0.0f), table_g(size + 1, 0.0f), table_b(size + 1, 0.0f);
  for (int i = 0; i < size; ++i) table_r[i] = words[i].r, table_g[i] = words[i].g, table_b[i] = words[i].b;
  const std::size_t n = w.asl.size();
  std::vector<float> ex(n), ey(n), ez(n), fr(n), fg(n), fb(n);
  for (std::size_t i = 0; i < n; ++i)
    ex[i] = w.asl[i].position.x, ey[i] = w.asl[i].position.y, ez[i] = w.asl[i].position.z, fr[i] = w.asl[i].flux.r,
    fg[i] = w.asl[i].flux.g, fb[i] = w.asl[i].flux.b;
  const float scale = w.rom.address_scale;
  constexpr std::size_t kBlock = 64;
  parallel_for(w.pixels.size(), 256, [&](std::size_t begin, std::size_t end) {
    for (std::size_t first = begin; first < end; first += kBlock) {
      const std::size_t count = std::min(kBlock, end - first);
      alignas(64) float px[kBlock], py[kBlock], pz[kBlock], br[kBlock] = {}, bg[kBlock] = {}, bb[kBlock] = {};
      for (std::size_t j = 0; j < count; ++j)
        px[j] = w.pixels[first + j].position.x, py[j] = w.pixels[first + j].position.y, pz[j] = w.pixels[first + j].position.z;
      for (std::size_t i = 0; i < n; ++i) {
        const float x = ex[i], y = ey[i], z = ez[i], r = fr[i], g = fg[i], b = fb[i];
        for (std::size_t j = 0; j < kBlock; ++j) {
          const float dx = px[j] - x, dy = py[j] - y, dz = pz[j] - z;
          const float d2 = dx * dx + dy * dy + dz * dz;
          // Branch-free, as a vectoriser needs it: d2 >= 0 and scale > 0, so a is never negative,
          // and the padding word at `size` stands for every address beyond the table.
          const float a = std::sqrt(std::max(d2, 0.0f)) * scale;
          const int address = static_cast<int>(std::min(a, static_cast<float>(size)));
          br[j] = br[j] + r * table_r[address];
          bg[j] = bg[j] + g * table_g[address];
          bb[j] = bb[j] + b * table_b[address];
        }
      }
      for (std::size_t j = 0; j < count; ++j) sums[first + j] = {br[j], bg[j], bb[j]};
    }
  });
}

bool identical(const std::vector<hls::Rgb<float>>& a, const std::vector<hls::Rgb<float>>& b) {
  for (std::size_t p = 0; p < a.size(); ++p)
    for (int c = 0; c < 3; ++c)
      if (std::bit_cast<uint32_t>(a[p][c]) != std::bit_cast<uint32_t>(b[p][c])) return false;
  return a.size() == b.size();
}

bool same_bits(const std::vector<hls::Rgb<float>>& sums, const Pass2Work& w, const std::vector<hls::Rgb<float>>& kernel) {
  std::vector<hls::Rgb<float>> out(sums.size());
  for (std::size_t p = 0; p < sums.size(); ++p) out[p] = hls::subsurface_output(sums[p], w.pixels[p].cos_phi, w.config);
  return identical(out, kernel);
}

}  // namespace

nlohmann::json measure_pass2_anchors(const PreparedFrame& frame, int repeats) {
  const Scene& scene = frame.scene;
  if (scene.algorithm.table_mapping != hls::TableMapping::Radius || scene.algorithm.table_interpolation)
    throw std::invalid_argument("the pass-2 anchors are written for the radius mapping without interpolation");
  const hls::KernelFormats formats;
  const PipelineInputs prepared = pipeline_inputs(frame, formats);
  Pass2Work w;
  w.asl = run_pass1<float>(scene, prepared, formats).asl;
  w.rom = rd_rom<float>(prepared.table, prepared.registers, formats.rd_rom);
  w.config = accumulator_config<float>(scene, prepared.registers, formats.accumulator);
  w.pixels = pixel_records<float>(frame.pixels, prepared.registers, formats.accumulator);

  // The kernel, both ways, through the same entry as float mode (pass 1 included in neither time).
  std::vector<hls::Rgb<float>> kernel(w.pixels.size()), scalar_kernel(w.pixels.size());
  const SimdPass2 simd = simd_pass2(scene, prepared.table, prepared.registers, formats, w.asl);
  const double simd_ms = best_ms(repeats, [&] {
    parallel_for(w.pixels.size(), 256, [&](std::size_t begin, std::size_t end) { simd.run(w.pixels, begin, end, kernel); });
  });
  const double scalar_kernel_ms = best_ms(repeats, [&] {
    parallel_for(w.pixels.size(), 256, [&](std::size_t begin, std::size_t end) {
      hls::Stream<hls::PixelRecord<float>> in("pixels");
      hls::Stream<hls::Rgb<float>> out("l_sss");
      for (std::size_t p = begin; p < end; ++p) in.write(w.pixels[p]);
      hls::accumulator(in, out, end - begin, w.asl, w.rom, w.config);
      for (std::size_t p = begin; p < end; ++p) scalar_kernel[p] = out.read();
    });
  });
  std::vector<hls::Rgb<float>> scalar_sums(w.pixels.size()), soa_sums(w.pixels.size());
  const double scalar_ms = best_ms(repeats, [&] { scalar_loop(w, scalar_sums); });
  const double soa_ms = best_ms(repeats, [&] { soa_loop(w, soa_sums); });
  const double pairs = static_cast<double>(w.pixels.size()) * static_cast<double>(w.asl.size());
  auto entry = [&](double ms, bool bits) {
    return nlohmann::json{{"ms", ms}, {"mpairs_per_s", pairs / (ms * 1e3)}, {"float_bits", bits}};
  };
  return {{"pairs", pairs}, {"threads", worker_count()}, {"simd_lanes", hls::SimdFloat::kLanes}, {"repeats", repeats},
          {"float_simd_kernel", entry(simd_ms, true)},
          {"float_scalar_kernel", entry(scalar_kernel_ms, identical(scalar_kernel, kernel))},
          {"scalar_loop", entry(scalar_ms, same_bits(scalar_sums, w, kernel))},
          {"soa_loop", entry(soa_ms, same_bits(soa_sums, w, kernel))},
          {"float_vs_soa_loop", soa_ms / simd_ms}, {"float_vs_scalar_loop", scalar_ms / simd_ms}};
}

}  // namespace sss
