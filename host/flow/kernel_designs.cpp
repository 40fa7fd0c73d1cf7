#include "host/flow/kernel_designs.h"

#include "hls/kernels/accumulator.h"
#include "hls/kernels/compactor.h"
#include "hls/kernels/rd_rom.h"
#include "hls/kernels/sampler.h"
#include "host/accel/kernel_pipeline.h"

#include <functional>
#include <random>

namespace sss {
namespace {

using hls::Fixed;
using hls::Traced;

// A port: a name and a format.
struct Port {
  std::string name;
  hls::Format format;
};

hls::Format bit_format() {
  hls::Format f;
  f.width = 1, f.frac = 0, f.is_signed = false;
  return f;
}
hls::Format word_format(int width) {
  hls::Format f;
  f.width = width, f.frac = 0, f.is_signed = false;
  return f;
}

// The visibility word of a port value: a plain word in C-simulation, a traced one when recording.
uint32_t visibility_word(const Fixed& v) { return static_cast<uint32_t>(v.raw()); }
hls::TracedWord visibility_word(const Traced& v) { return hls::TracedWord(v.node(), v.shape().width); }

// A kernel call as a function of its port values, in port order, for both number types.
struct KernelCall {
  std::function<std::vector<Fixed>(const std::vector<Fixed>&)> fixed;
  std::function<std::vector<Traced>(const std::vector<Traced>&)> traced;
};

Fixed random_value(std::mt19937_64& rng, const hls::Format& f) {
  const uint64_t span = static_cast<uint64_t>(f.max_raw() - f.min_raw());
  const uint64_t offset = span == ~uint64_t{0} ? rng() : rng() % (span + 1);
  return Fixed(f.min_raw() + static_cast<int64_t>(offset), f.width, f.frac, f.is_signed);
}

KernelDesign make_design(const std::string& name, const std::string& description, const std::vector<Port>& inputs,
                         const std::vector<std::string>& outputs, const KernelCall& call,
                         const std::vector<std::vector<Fixed>>& frame_inputs, int random_vectors, std::mt19937_64& rng) {
  KernelDesign design;
  design.name = name;
  design.description = description;
  {
    hls::TraceScope scope(design.graph);
    std::vector<Traced> ports;
    for (const Port& p : inputs) ports.push_back(Traced::input(p.name, p.format));
    const std::vector<Traced> results = call.traced(ports);
    for (std::size_t k = 0; k < results.size(); ++k) results[k].output(outputs[k]);
  }
  auto add_vector = [&](const std::vector<Fixed>& in) {
    std::vector<Fixed> row = in;
    for (const Fixed& out : call.fixed(in)) row.push_back(out);
    design.vectors.push_back(std::move(row));
  };
  for (const auto& in : frame_inputs) add_vector(in);
  // The extremes (the stability suite's kernel-level cases, checked in co-simulation too): every
  // port at its smallest, largest and zero value, alone and all together.
  if (random_vectors > 0) {
    auto extreme = [](const hls::Format& f, int which) {
      const int64_t raw = which == 0 ? f.min_raw() : which == 1 ? f.max_raw() : 0;
      return Fixed(raw, f.width, f.frac, f.is_signed);
    };
    for (int which = 0; which < 3; ++which) {
      std::vector<Fixed> all;
      for (const Port& p : inputs) all.push_back(extreme(p.format, which));
      add_vector(all);
      for (std::size_t k = 0; k < inputs.size(); ++k)
        for (int other = 0; other < 3; ++other) {
          std::vector<Fixed> one = all;
          one[k] = extreme(inputs[k].format, other);
          if (other != which) add_vector(one);
        }
    }
  }
  for (int v = 0; v < random_vectors; ++v) {
    std::vector<Fixed> in;
    for (const Port& p : inputs) in.push_back(random_value(rng, p.format));
    add_vector(in);
  }
  return design;
}

}  // namespace

nlohmann::json KernelDesign::vectors_json() const {
  auto port = [&](const std::string& name, const hls::Shape& shape) {
    return nlohmann::json{{"name", name}, {"width", shape.width}, {"frac", shape.frac}, {"signed", shape.is_signed}};
  };
  nlohmann::json in = nlohmann::json::array(), out = nlohmann::json::array();
  for (const hls::TraceNode& n : graph.nodes)
    if (n.op == hls::TraceOp::Input) in.push_back(port(n.name, n.shape));
  for (const auto& [name, node] : graph.outputs) out.push_back(port(name, graph.nodes[node].shape));
  nlohmann::json rows = nlohmann::json::array();
  for (const auto& row : vectors) {
    nlohmann::json words = nlohmann::json::array();
    for (const Fixed& v : row) {
      const uint64_t mask = v.width() >= 64 ? ~uint64_t{0} : (uint64_t{1} << v.width()) - 1;
      words.push_back(static_cast<uint64_t>(v.raw()) & mask);
    }
    rows.push_back(words);
  }
  return {{"kernel", name}, {"description", description}, {"inputs", in}, {"outputs", out}, {"vectors", rows}};
}

FrameWork fixed_point_frame_work(const FrameInputs& frame, const Profile& profile) {
  const KernelFrame prepared = kernel_frame(frame, profile.formats);
  const auto entries = stl_entries<Fixed>(frame.scene, prepared, profile.formats);
  hls::Stream<hls::StlEntry<Fixed>> stl("stl");
  hls::Stream<hls::VisibilityWord> visibility("visibility");
  for (const auto& e : entries) stl.write(e);
  for (uint32_t w : prepared.surface.visibility) visibility.write(w);
  hls::Stream<hls::IrradianceSample<Fixed>> irradiance("irradiance");
  hls::sampler(stl, visibility, irradiance, entries.size(), sampler_config<Fixed>(frame.scene, prepared.scales, profile.formats.sampler));
  std::vector<hls::AslEntry<Fixed>> asl;
  const Fixed threshold = hls::constant<Fixed>(frame.scene.algorithm.threshold / prepared.scales.irradiance_scale,
                                               profile.formats.sampler.irradiance);
  const hls::CompactorCounts counts = hls::compactor(irradiance, entries.size(), threshold, asl,
                                                     static_cast<std::size_t>(frame.scene.algorithm.asl_capacity),
                                                     profile.formats.compactor);
  return {static_cast<int>(entries.size()), static_cast<int>(counts.kept), static_cast<int>(frame.pixels.size())};
}

std::vector<KernelDesign> trace_kernels(const FrameInputs& frame, const Profile& profile, int random_vectors, uint64_t seed) {
  const Scene& scene = frame.scene;
  const hls::KernelFormats& f = profile.formats;
  const KernelFrame prepared = kernel_frame(frame, f);
  const KernelScales& k = prepared.scales;
  std::mt19937_64 rng(seed);
  std::vector<KernelDesign> designs;
  const int words = hls::visibility_words(static_cast<int>(scene.lights.size()));

  // Sampler: one STL entry and its visibility words to E.
  {
    std::vector<Port> inputs = {{"x", f.sampler.position}, {"y", f.sampler.position}, {"z", f.sampler.position},
                                {"nx", f.sampler.normal},  {"ny", f.sampler.normal},  {"nz", f.sampler.normal}};
    for (int w = 0; w < words; ++w) inputs.push_back({"visibility" + std::to_string(w), word_format(32)});
    auto body = [&](const auto& in, const auto& config) {
      using Num = std::decay_t<decltype(in[0])>;
      const hls::StlEntry<Num> entry{{in[0], in[1], in[2]}, {in[3], in[4], in[5]}, Num()};
      std::vector<decltype(visibility_word(in[0]))> bits;
      for (int w = 0; w < words; ++w) bits.push_back(visibility_word(in[6 + w]));
      const hls::Rgb<Num> e = hls::irradiance_at(entry, bits.data(), config);
      return std::vector<Num>{e.r, e.g, e.b};
    };
    const auto fixed_config = sampler_config<Fixed>(scene, k, f.sampler);
    KernelCall call{[&](const std::vector<Fixed>& in) { return body(in, fixed_config); },
                    [&](const std::vector<Traced>& in) { return body(in, sampler_config<Traced>(scene, k, f.sampler)); }};
    std::vector<std::vector<Fixed>> frame_inputs;
    const auto entries = stl_entries<Fixed>(scene, prepared, f);
    for (std::size_t i = 0; i < entries.size(); ++i) {
      std::vector<Fixed> in = {entries[i].position.x, entries[i].position.y, entries[i].position.z,
                               entries[i].normal.x,   entries[i].normal.y,   entries[i].normal.z};
      for (int w = 0; w < words; ++w) in.push_back(Fixed(prepared.surface.visibility[i * words + w], 32, 0, false));
      frame_inputs.push_back(in);
    }
    designs.push_back(make_design("sampler", "irradiance E of one STL entry from every light (eq. 3)", inputs,
                                  {"e_r", "e_g", "e_b"}, call, frame_inputs, random_vectors, rng));
  }

  // Compactor: one irradiance sample to its keep flag (above the threshold) and ASL word.
  {
    const hls::Format& e = f.sampler.irradiance;
    const std::vector<Port> inputs = {{"x", f.sampler.position}, {"y", f.sampler.position}, {"z", f.sampler.position},
                                      {"e_r", e}, {"e_g", e}, {"e_b", e}, {"area", f.compactor.area}};
    auto body = [&](const auto& in) {
      using Num = std::decay_t<decltype(in[0])>;
      const hls::IrradianceSample<Num> sample{{in[0], in[1], in[2]}, {in[3], in[4], in[5]}, in[6]};
      const Num threshold = hls::constant<Num>(scene.algorithm.threshold / k.irradiance_scale, e);
      const Num keep = hls::select(hls::above_threshold(sample, threshold), hls::constant<Num>(1.0, bit_format()),
                                   hls::constant<Num>(0.0, bit_format()));
      const hls::AslEntry<Num> word = hls::asl_entry(sample, f.compactor);
      return std::vector<Num>{keep, word.flux.r, word.flux.g, word.flux.b};
    };
    KernelCall call{[&](const std::vector<Fixed>& in) { return body(in); }, [&](const std::vector<Traced>& in) { return body(in); }};
    std::vector<std::vector<Fixed>> frame_inputs;
    const auto config = sampler_config<Fixed>(scene, k, f.sampler);
    const auto entries = stl_entries<Fixed>(scene, prepared, f);
    for (std::size_t i = 0; i < entries.size(); ++i) {
      const hls::Rgb<Fixed> irradiance = hls::irradiance_at(entries[i], &prepared.surface.visibility[i * words], config);
      frame_inputs.push_back({entries[i].position.x, entries[i].position.y, entries[i].position.z, irradiance.r, irradiance.g,
                              irradiance.b, entries[i].area});
    }
    designs.push_back(make_design("compactor", "keep flag and ASL word (E * area) of one irradiance sample", inputs,
                                  {"keep", "flux_r", "flux_g", "flux_b"}, call, frame_inputs, random_vectors, rng));
  }

  // The accumulator lane, unit by unit: |x_out - x_in|^2, the Rd ROM's address unit, its table
  // (a unit of its own so that its address arrives from a register: a block RAM), and B += E Rd.
  const auto fixed_rom = rd_rom<Fixed>(prepared.table, k, f.rd_rom);
  const auto fixed_entries = stl_entries<Fixed>(scene, prepared, f);
  const auto fixed_records = pixel_records<Fixed>(frame, k, f.accumulator);
  const hls::AccumulatorFormats& af = f.accumulator;
  // From the frame: the distances of two pixels to every STL entry.
  std::vector<Fixed> frame_distances;
  for (std::size_t p = 0; p < std::min<std::size_t>(fixed_records.size(), 2); ++p)
    for (const auto& entry : fixed_entries)
      frame_distances.push_back(hls::distance_squared(fixed_records[p * fixed_records.size() / 2].position, entry.position, af));
  {
    const hls::Format& ep = f.sampler.position;
    const std::vector<Port> inputs = {{"x", af.position}, {"y", af.position}, {"z", af.position},
                                      {"ex", ep}, {"ey", ep}, {"ez", ep}};
    auto body = [&](const auto& in) {
      using Num = std::decay_t<decltype(in[0])>;
      return std::vector<Num>{hls::distance_squared(hls::Vec3<Num>{in[0], in[1], in[2]}, hls::Vec3<Num>{in[3], in[4], in[5]}, af)};
    };
    KernelCall call{[&](const std::vector<Fixed>& in) { return body(in); }, [&](const std::vector<Traced>& in) { return body(in); }};
    std::vector<std::vector<Fixed>> frame_inputs;
    for (std::size_t p = 0; p < std::min<std::size_t>(fixed_records.size(), 2); ++p)
      for (const auto& entry : fixed_entries) {
        const auto& x = fixed_records[p * fixed_records.size() / 2].position;
        frame_inputs.push_back({x.x, x.y, x.z, entry.position.x, entry.position.y, entry.position.z});
      }
    designs.push_back(make_design("accumulator_distance", "the squared distance |x_out - x_in|^2 of one lane", inputs,
                                  {"distance2"}, call, frame_inputs, random_vectors, rng));
  }
  const int address_bits = hls::address_width(prepared.table.entries.size());
  const hls::Format lower_format = word_format(address_bits), upper_format = word_format(address_bits + 1);
  auto index_value = [](uint32_t index, const hls::Format& format) { return Fixed(index, format.width, 0, false); };
  {
    auto traced = [&](const std::vector<Traced>& in) {
      const auto rom = rd_rom<Traced>(prepared.table, k, f.rd_rom);
      const auto a = rom.address_of(in[0]);
      // Ports are Traced values; an index becomes one of the same node.
      return std::vector<Traced>{Traced(a.lower.node(), {a.lower.width(), 0, false}),
                                 Traced(a.upper.node(), {a.upper.width(), 0, false}), a.weight};
    };
    auto fixed = [&](const std::vector<Fixed>& in) {
      const auto a = fixed_rom.address_of(in[0]);
      return std::vector<Fixed>{index_value(a.lower, lower_format), index_value(a.upper, upper_format), a.weight};
    };
    std::vector<std::vector<Fixed>> frame_inputs;
    for (const Fixed& d2 : frame_distances) frame_inputs.push_back({d2});
    designs.push_back(make_design("rd_rom_address", "the Rd ROM's address unit: r^2 to the word address by the mapping",
                                  {{"distance2", af.distance2}}, {"lower", "upper", "weight"}, {fixed, traced}, frame_inputs,
                                  random_vectors, rng));
  }
  {
    const std::vector<Port> inputs = {{"lower", lower_format}, {"upper", upper_format}, {"weight", f.rd_rom.fraction}};
    auto traced = [&](const std::vector<Traced>& in) {
      const auto rom = rd_rom<Traced>(prepared.table, k, f.rd_rom);
      const hls::RdAddress<Traced, hls::TracedIndex> a{hls::TracedIndex(in[0].node(), in[0].shape().width),
                                                       hls::TracedIndex(in[1].node(), in[1].shape().width), in[2]};
      const hls::Rgb<Traced> rd = rom.read(a);
      return std::vector<Traced>{rd.r, rd.g, rd.b};
    };
    auto fixed = [&](const std::vector<Fixed>& in) {
      const hls::Rgb<Fixed> rd = fixed_rom.read(hls::RdAddress<Fixed, uint32_t>{static_cast<uint32_t>(in[0].raw()),
                                                                                 static_cast<uint32_t>(in[1].raw()), in[2]});
      return std::vector<Fixed>{rd.r, rd.g, rd.b};
    };
    std::vector<std::vector<Fixed>> frame_inputs;
    for (const Fixed& d2 : frame_distances) {
      const auto a = fixed_rom.address_of(d2);
      frame_inputs.push_back({index_value(a.lower, lower_format), index_value(a.upper, upper_format), a.weight});
    }
    designs.push_back(make_design("rd_rom_table", "the Rd ROM's table: the word(s) at an address, per channel", inputs,
                                  {"rd_r", "rd_g", "rd_b"}, {fixed, traced}, frame_inputs, random_vectors, rng));
  }
  {
    const hls::Format& flux = f.compactor.flux;
    const hls::Format& entry = f.rd_rom.entry;
    const std::vector<Port> inputs = {{"b_r", af.sum}, {"b_g", af.sum}, {"b_b", af.sum}, {"flux_r", flux}, {"flux_g", flux},
                                      {"flux_b", flux}, {"rd_r", entry}, {"rd_g", entry}, {"rd_b", entry}};
    auto body = [&](const auto& in) {
      using Num = std::decay_t<decltype(in[0])>;
      hls::Rgb<Num> b{in[0], in[1], in[2]};
      hls::multiply_accumulate(b, hls::Rgb<Num>{in[3], in[4], in[5]}, hls::Rgb<Num>{in[6], in[7], in[8]}, af);
      return std::vector<Num>{b.r, b.g, b.b};
    };
    KernelCall call{[&](const std::vector<Fixed>& in) { return body(in); }, [&](const std::vector<Traced>& in) { return body(in); }};
    // From the frame: the running sums of one pixel over the whole STL as if every entry were kept.
    std::vector<std::vector<Fixed>> frame_inputs;
    if (!fixed_records.empty()) {
      const hls::PixelRecord<Fixed>& pixel = fixed_records[fixed_records.size() / 2];
      const Fixed zero = hls::constant<Fixed>(0.0, af.sum), unit = hls::constant<Fixed>(1.0, flux);
      hls::Rgb<Fixed> b{zero, zero, zero};
      for (const auto& e : fixed_entries) {
        const hls::Rgb<Fixed> rd = fixed_rom.lookup(hls::distance_squared(pixel.position, e.position, af));
        frame_inputs.push_back({b.r, b.g, b.b, unit, unit, unit, rd.r, rd.g, rd.b});
        hls::multiply_accumulate(b, hls::Rgb<Fixed>{unit, unit, unit}, rd, af);
      }
    }
    designs.push_back(make_design("accumulator_mac", "one lane's B += (E * area) * Rd (eq. 2)", inputs, {"b_r", "b_g", "b_b"},
                                  call, frame_inputs, random_vectors, rng));
  }

  // Accumulator output stage: L_sss = Ft(cos phi) / pi * scale * B.
  {
    const std::vector<Port> inputs = {{"b_r", af.sum}, {"b_g", af.sum}, {"b_b", af.sum}, {"cos_phi", af.cos}};
    auto body = [&](const auto& in, const auto& config) {
      using Num = std::decay_t<decltype(in[0])>;
      const hls::Rgb<Num> l = hls::subsurface_output(hls::Rgb<Num>{in[0], in[1], in[2]}, in[3], config);
      return std::vector<Num>{l.r, l.g, l.b};
    };
    const auto fixed_config = accumulator_config<Fixed>(scene, k, af);
    KernelCall call{[&](const std::vector<Fixed>& in) { return body(in, fixed_config); },
                    [&](const std::vector<Traced>& in) { return body(in, accumulator_config<Traced>(scene, k, af)); }};
    designs.push_back(make_design("accumulator_output", "the output scale Ft(cos phi) / pi * table scale * B (eq. 1)",
                                  inputs, {"l_r", "l_g", "l_b"}, call, {}, random_vectors, rng));
  }
  return designs;
}

}  // namespace sss
