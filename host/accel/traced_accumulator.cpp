#include "host/accel/traced_accumulator.h"

#include <algorithm>
#include <stdexcept>
#include <string>

namespace sss {
namespace {

using hls::Fixed;
using hls::Traced;

constexpr std::array<const char*, 3> kSum = {"b_r", "b_g", "b_b"}, kPosition = {"x", "y", "z"},
                                     kEntryPosition = {"ex", "ey", "ez"}, kFlux = {"flux_r", "flux_g", "flux_b"};

// The same ROM with its words and scale as constants of the recording.
hls::RdRom<Traced> traced_rom(const hls::RdRom<Fixed>& rom) {
  hls::RdRom<Traced> traced;
  traced.mapping = rom.mapping;
  traced.interpolate = rom.interpolate;
  traced.log_mantissa_bits = rom.log_mantissa_bits;
  traced.formats = rom.formats;
  traced.address_scale = hls::literal(rom.address_scale);
  auto word = [](const hls::Rgb<Fixed>& w) { return hls::Rgb<Traced>{hls::literal(w.r), hls::literal(w.g), hls::literal(w.b)}; };
  std::vector<hls::Rgb<Traced>> words;
  for (const hls::Rgb<Fixed>& w : rom.table.words()) words.push_back(word(w));
  traced.table = hls::Rom<hls::Rgb<Traced>>(std::move(words), word(rom.table.read(rom.table.size())));
  return traced;
}

hls::TraceGraph record_step(const hls::RdRom<Fixed>& rom, const hls::AccumulatorFormats& f, const hls::Format& entry_position,
                            const hls::Format& flux) {
  hls::TraceGraph graph;
  hls::TraceScope scope(graph);
  auto inputs = [](const std::array<const char*, 3>& names, const hls::Format& format) {
    return std::array<Traced, 3>{Traced::input(names[0], format), Traced::input(names[1], format), Traced::input(names[2], format)};
  };
  const auto b = inputs(kSum, f.sum), x = inputs(kPosition, f.position), e = inputs(kEntryPosition, entry_position),
             power = inputs(kFlux, flux);
  hls::Rgb<Traced> sum{b[0], b[1], b[2]};
  hls::accumulate(sum, {x[0], x[1], x[2]}, {{e[0], e[1], e[2]}, {power[0], power[1], power[2]}}, traced_rom(rom), f);
  for (int c = 0; c < 3; ++c) sum[c].output(kSum[c]);
  return graph;
}

// The raw bits of v, which must have the shape the program was recorded with.
int64_t raw_in(const Fixed& v, const hls::Shape& shape, const char* what) {
  if (v.shape() != shape) throw std::invalid_argument(std::string("traced accumulator: ") + what + " has the wrong format");
  return v.raw();
}

}  // namespace

TracedAccumulator::TracedAccumulator(const hls::RdRom<Fixed>& rom, const hls::AccumulatorConfig<Fixed>& config,
                                     const hls::Format& entry_position, const hls::Format& flux)
    : config_(config), program_(record_step(rom, config.formats, entry_position, flux), kBatch) {
  for (int c = 0; c < 3; ++c) {
    sum_[c] = program_.input_index(kSum[c]);
    position_[c] = program_.input_index(kPosition[c]);
    entry_position_[c] = program_.input_index(kEntryPosition[c]);
    flux_[c] = program_.input_index(kFlux[c]);
    program_.carry(c, sum_[c]);  // each run's B is the next run's: the outputs are the sums' inputs
    program_.broadcast(entry_position_[c]);  // an entry's fields: one value for every pixel
    program_.broadcast(flux_[c]);
  }
}

void TracedAccumulator::run(hls::Stream<hls::PixelRecord<Fixed>>& pixels, hls::Stream<hls::Rgb<Fixed>>& out, std::size_t count,
                            const std::vector<hls::AslEntry<Fixed>>& asl) const {
  hls::TraceProgram::Registers registers = program_.registers();
  std::array<int64_t*, 3> sum, position, entry_position, flux;
  for (int c = 0; c < 3; ++c) {
    sum[c] = program_.input(registers, sum_[c]);
    position[c] = program_.input(registers, position_[c]);
    entry_position[c] = program_.input(registers, entry_position_[c]);
    flux[c] = program_.input(registers, flux_[c]);
  }
  // The ASL as raw words, checked once.
  std::vector<std::array<int64_t, 6>> entries;
  for (const hls::AslEntry<Fixed>& entry : asl) {
    const hls::Vec3<Fixed>& p = entry.position;
    auto position_raw = [&](const Fixed& v) { return raw_in(v, program_.input_shape(entry_position_[0]), "an ASL position"); };
    auto flux_raw = [&](const Fixed& v) { return raw_in(v, program_.input_shape(flux_[0]), "an ASL flux"); };
    entries.push_back({position_raw(p.x), position_raw(p.y), position_raw(p.z), flux_raw(entry.flux.r),
                       flux_raw(entry.flux.g), flux_raw(entry.flux.b)});
  }
  const int64_t zero = hls::constant<Fixed>(0.0, config_.formats.sum).raw();
  std::vector<Fixed> cos_phi(kBatch);
  for (std::size_t first = 0; first < count; first += kBatch) {
    const int active = static_cast<int>(std::min<std::size_t>(kBatch, count - first));
    for (int lane = 0; lane < active; ++lane) {
      const hls::PixelRecord<Fixed> pixel = pixels.read();
      const hls::Vec3<Fixed>& x = pixel.position;
      const hls::Shape& shape = program_.input_shape(position_[0]);
      position[0][lane] = raw_in(x.x, shape, "a pixel position");
      position[1][lane] = raw_in(x.y, shape, "a pixel position");
      position[2][lane] = raw_in(x.z, shape, "a pixel position");
      cos_phi[lane] = pixel.cos_phi;
      for (int c = 0; c < 3; ++c) sum[c][lane] = zero;
    }
    for (const auto& entry : entries) {
      for (int c = 0; c < 3; ++c) {
        entry_position[c][0] = entry[c];
        flux[c][0] = entry[3 + c];
      }
      program_.run(registers, active);
    }
    for (int lane = 0; lane < active; ++lane) {
      hls::Rgb<Fixed> b;
      for (int c = 0; c < 3; ++c) b[c] = Fixed(sum[c][lane], program_.output_shape(c));
      out.write(hls::subsurface_output(b, cos_phi[lane], config_));
    }
  }
}

}  // namespace sss
