#include "host/kernel_designs.h"

#include "hls/kernels/accumulator.h"
#include "hls/kernels/compactor.h"
#include "hls/kernels/rd_rom.h"
#include "hls/kernels/sampler.h"
#include "host/kernel_pipeline.h"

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
  for (const Port& p : inputs) design.inputs.push_back(p.name);
  design.outputs = outputs;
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

  // Rd ROM: a squared distance to Rd per channel.
  const auto fixed_rom = rd_rom<Fixed>(prepared.table, k, f.rd_rom);
  const auto fixed_entries = stl_entries<Fixed>(scene, prepared, f);
  const auto fixed_records = pixel_records<Fixed>(frame, k, f.accumulator);
  {
    auto body = [&](const auto& in, const auto& rom) {
      using Num = std::decay_t<decltype(in[0])>;
      const hls::Rgb<Num> rd = rom.lookup(in[0]);
      return std::vector<Num>{rd.r, rd.g, rd.b};
    };
    KernelCall call{[&](const std::vector<Fixed>& in) { return body(in, fixed_rom); },
                    [&](const std::vector<Traced>& in) { return body(in, rd_rom<Traced>(prepared.table, k, f.rd_rom)); }};
    std::vector<std::vector<Fixed>> frame_inputs;
    for (std::size_t p = 0; p < std::min<std::size_t>(fixed_records.size(), 2); ++p)
      for (const auto& entry : fixed_entries) {
        const hls::Vec3<Fixed> d = fixed_records[p * fixed_records.size() / 2].position - entry.position;
        frame_inputs.push_back({hls::quantize(hls::dot(d, d), f.accumulator.distance2)});
      }
    designs.push_back(make_design("rd_rom", "Rd per channel of one squared distance (address mapping and table)",
                                  {{"distance2", f.accumulator.distance2}}, {"rd_r", "rd_g", "rd_b"}, call, frame_inputs,
                                  random_vectors, rng));
  }

  // Accumulator: one step B += flux * Rd(|x_out - x_in|) of one lane.
  const hls::AccumulatorFormats& af = f.accumulator;
  {
    const hls::Format& flux = f.compactor.flux;
    const std::vector<Port> inputs = {{"b_r", af.sum}, {"b_g", af.sum}, {"b_b", af.sum},
                                      {"x", af.position}, {"y", af.position}, {"z", af.position},
                                      {"ex", f.sampler.position}, {"ey", f.sampler.position}, {"ez", f.sampler.position},
                                      {"flux_r", flux}, {"flux_g", flux}, {"flux_b", flux}};
    auto body = [&](const auto& in, const auto& rom) {
      using Num = std::decay_t<decltype(in[0])>;
      hls::Rgb<Num> b{in[0], in[1], in[2]};
      hls::accumulate(b, hls::Vec3<Num>{in[3], in[4], in[5]}, hls::AslEntry<Num>{{in[6], in[7], in[8]}, {in[9], in[10], in[11]}},
                      rom, af);
      return std::vector<Num>{b.r, b.g, b.b};
    };
    KernelCall call{[&](const std::vector<Fixed>& in) { return body(in, fixed_rom); },
                    [&](const std::vector<Traced>& in) { return body(in, rd_rom<Traced>(prepared.table, k, f.rd_rom)); }};
    // From the frame: the running sums of one pixel over the whole STL as if every entry were kept.
    std::vector<std::vector<Fixed>> frame_inputs;
    if (!fixed_records.empty()) {
      const hls::PixelRecord<Fixed>& pixel = fixed_records[fixed_records.size() / 2];
      const Fixed zero = hls::constant<Fixed>(0.0, af.sum);
      hls::Rgb<Fixed> b{zero, zero, zero};
      const Fixed unit_flux = hls::constant<Fixed>(1.0, flux);
      for (const auto& entry : fixed_entries) {
        frame_inputs.push_back({b.r, b.g, b.b, pixel.position.x, pixel.position.y, pixel.position.z, entry.position.x,
                                entry.position.y, entry.position.z, unit_flux, unit_flux, unit_flux});
        hls::accumulate(b, pixel.position, hls::AslEntry<Fixed>{entry.position, {unit_flux, unit_flux, unit_flux}}, fixed_rom, af);
      }
    }
    designs.push_back(make_design("accumulator", "one lane's step B += (E * area) * Rd(|x_out - x_in|) (eq. 2)", inputs,
                                  {"b_r", "b_g", "b_b"}, call, frame_inputs, random_vectors, rng));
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
