#include "host/flow/traced_units.h"

#include "hls/kernels/accumulator.h"
#include "hls/kernels/compactor.h"
#include "hls/kernels/rd_rom.h"
#include "hls/kernels/sampler.h"
#include "host/accel/kernel_pipeline.h"

#include <functional>
#include <map>
#include <random>
#include <stdexcept>

namespace sss {
namespace {

using hls::Fixed;
using hls::Traced;
using hls::pipeline::Field;
using hls::pipeline::Unit;

// A unit's port values by name, for either number type.
template <class Num>
class Ports {
 public:
  Ports(const Unit& unit, const std::vector<Num>& values) : unit_(unit), values_(values) {}
  const Num& operator[](const std::string& name) const {
    for (std::size_t k = 0; k < unit_.inputs.size(); ++k)
      if (unit_.inputs[k].name == name) return values_[k];
    throw std::logic_error("unit " + unit_.name + ": no input port '" + name + "'");
  }
  bool has(const std::string& name) const {
    for (const Field& f : unit_.inputs)
      if (f.name == name) return true;
    return false;
  }

 private:
  const Unit& unit_;
  const std::vector<Num>& values_;
};

template <class Num>
using Named = std::map<std::string, Num>;

// A record from the ports its layout names (fields without a port keep their default).
template <class Record, class Num>
Record record_from(const Ports<Num>& in, const hls::KernelFormats& f) {
  Record record{};
  visit_fields(record, f, [&](const char* name, Num& member, const hls::Format&, const char*) {
    if (in.has(name)) member = in[name];
  });
  return record;
}

// A record's fields by name.
template <class Num, class Record>
void add_fields(Named<Num>& out, const Record& record, const hls::KernelFormats& f) {
  visit_fields(record, f, [&](const char* name, const Num& member, const hls::Format&, const char*) { out.emplace(name, member); });
}
template <class Num>
void add_rgb(Named<Num>& out, const std::string& prefix, const hls::Rgb<Num>& c) {
  out.emplace(prefix + "_r", c.r), out.emplace(prefix + "_g", c.g), out.emplace(prefix + "_b", c.b);
}

// Named values in the order of `ports`; every port must be named.
template <class Num>
std::vector<Num> in_port_order(const Unit& unit, const std::vector<Field>& ports, const Named<Num>& values, const char* side) {
  std::vector<Num> ordered;
  for (const Field& port : ports) {
    const auto it = values.find(port.name);
    if (it == values.end()) throw std::logic_error("unit " + unit.name + ": nothing computes " + side + " '" + port.name + "'");
    ordered.push_back(it->second);
  }
  return ordered;
}

// A unit call: its outputs by name from its ports, for both number types.
struct UnitCall {
  std::function<Named<Fixed>(const Ports<Fixed>&)> fixed;
  std::function<Named<Traced>(const Ports<Traced>&)> traced;
};

Fixed random_value(std::mt19937_64& rng, const hls::Format& f) {
  const uint64_t span = static_cast<uint64_t>(f.max_raw() - f.min_raw());
  const uint64_t offset = span == ~uint64_t{0} ? rng() : rng() % (span + 1);
  return Fixed(f.min_raw() + static_cast<int64_t>(offset), f.width, f.frac, f.is_signed);
}

TracedUnit make_unit(const Unit& unit, const UnitCall& call, const std::vector<Named<Fixed>>& frame_inputs,
                     int random_vectors, std::mt19937_64& rng) {
  TracedUnit traced{unit, {}, {}};
  {
    hls::TraceScope scope(traced.graph);
    std::vector<Traced> ports;
    for (const Field& p : unit.inputs) ports.push_back(Traced::input(p.name, p.format));
    const std::vector<Traced> results = in_port_order(unit, unit.outputs, call.traced(Ports<Traced>(unit, ports)), "output");
    for (std::size_t k = 0; k < results.size(); ++k) {
      const hls::Format& want = unit.outputs[k].format;
      const hls::Shape& got = results[k].shape();
      if (got.width != want.width || got.frac != want.frac || got.is_signed != want.is_signed)
        throw std::logic_error("unit " + unit.name + ": output '" + unit.outputs[k].name + "' is " + std::to_string(got.width) +
                               "." + std::to_string(got.frac) + " from the kernel, " + std::to_string(want.width) + "." +
                               std::to_string(want.frac) + " in the pipeline description");
      results[k].output(unit.outputs[k].name);
    }
  }
  auto add_vector = [&](const std::vector<Fixed>& in) {
    std::vector<Fixed> row = in;
    for (const Fixed& out : in_port_order(unit, unit.outputs, call.fixed(Ports<Fixed>(unit, in)), "output")) row.push_back(out);
    traced.vectors.push_back(std::move(row));
  };
  for (const auto& in : frame_inputs) add_vector(in_port_order(unit, unit.inputs, in, "input"));
  // The extremes (the stability suite's kernel-level cases, checked in co-simulation too): every
  // port at its smallest, largest and zero value, alone and all together.
  if (random_vectors > 0) {
    auto extreme = [](const hls::Format& f, int which) {
      const int64_t raw = which == 0 ? f.min_raw() : which == 1 ? f.max_raw() : 0;
      return Fixed(raw, f.width, f.frac, f.is_signed);
    };
    for (int which = 0; which < 3; ++which) {
      std::vector<Fixed> all;
      for (const Field& p : unit.inputs) all.push_back(extreme(p.format, which));
      add_vector(all);
      for (std::size_t k = 0; k < unit.inputs.size(); ++k)
        for (int other = 0; other < 3; ++other) {
          std::vector<Fixed> one = all;
          one[k] = extreme(unit.inputs[k].format, other);
          if (other != which) add_vector(one);
        }
    }
  }
  for (int v = 0; v < random_vectors; ++v) {
    std::vector<Fixed> in;
    for (const Field& p : unit.inputs) in.push_back(random_value(rng, p.format));
    add_vector(in);
  }
  return traced;
}

}  // namespace

std::vector<TracedUnit> trace_units(const hls::pipeline::Description& description, const PreparedFrame& frame,
                                    const Profile& profile, int random_vectors, uint64_t seed) {
  const Scene& scene = frame.scene;
  const hls::KernelFormats& f = profile.formats;
  const hls::AccumulatorFormats& af = f.accumulator;
  const PipelineInputs prepared = pipeline_inputs(frame, f);
  const PipelineRegisters& k = prepared.registers;
  const std::size_t lights = scene.lights.size();
  const std::vector<std::string> coverage_names = hls::pipeline::coverage_fields(static_cast<int>(lights));
  const auto coverage = stl_coverage<Fixed>(prepared, f);
  const auto entries = stl_entries<Fixed>(scene, prepared, f);
  const auto records = pixel_records<Fixed>(frame.pixels, k, af);
  const auto fixed_rom = rd_rom<Fixed>(prepared.table, k, f.rd_rom);
  const auto fixed_sampler = sampler_config<Fixed>(scene, k, f.sampler);
  std::map<std::string, UnitCall> calls;
  std::map<std::string, std::vector<Named<Fixed>>> frame_inputs;

  // Sampler: one STL entry and the coverage of every light to E.
  auto sampler = [&](const auto& in, const auto& config) {
    using Num = std::decay_t<decltype(in["x"])>;
    const auto entry = record_from<hls::StlEntry<Num>>(in, f);
    std::vector<Num> entry_coverage;
    for (const std::string& name : coverage_names) entry_coverage.push_back(in[name]);
    Named<Num> out;
    add_rgb(out, "e", hls::irradiance_at(entry, entry_coverage.data(), config));
    return out;
  };
  calls["sampler"] = {[&](const Ports<Fixed>& in) { return sampler(in, fixed_sampler); },
                      [&](const Ports<Traced>& in) { return sampler(in, sampler_config<Traced>(scene, k, f.sampler)); }};
  for (std::size_t i = 0; i < entries.size(); ++i) {
    Named<Fixed> in;
    add_fields(in, entries[i], f);
    for (std::size_t l = 0; l < lights; ++l) in.emplace(coverage_names[l], coverage[i * lights + l]);
    frame_inputs["sampler"].push_back(in);
  }

  // Compactor: one irradiance sample to its keep flag (above the threshold) and its ASL word's
  // computed fields.
  auto compactor = [&](const auto& in) {
    using Num = std::decay_t<decltype(in["x"])>;
    const auto sample = record_from<hls::IrradianceSample<Num>>(in, f);
    const Num threshold = hls::constant<Num>(scene.algorithm.threshold / k.irradiance_scale, f.sampler.irradiance);
    const hls::Format bit = hls::pipeline::detail::word_format(1);
    Named<Num> out;
    out.emplace("keep", hls::select(hls::above_threshold(sample, threshold), hls::constant<Num>(1.0, bit),
                                    hls::constant<Num>(0.0, bit)));
    add_fields(out, hls::asl_entry(sample, f.compactor), f);
    return out;
  };
  calls["compactor"] = {compactor, compactor};
  for (std::size_t i = 0; i < entries.size(); ++i) {
    const hls::Rgb<Fixed> e = hls::irradiance_at(entries[i], &coverage[i * lights], fixed_sampler);
    Named<Fixed> in;
    add_fields(in, hls::IrradianceSample<Fixed>{entries[i].position, e, entries[i].area}, f);
    frame_inputs["compactor"].push_back(in);
  }

  // The accumulator lane, unit by unit: |x_out - x_in|^2, the Rd ROM's address unit, its table
  // (a unit of its own so that its address arrives from a register: a block RAM), and B += E Rd.
  auto distance = [&](const auto& in) {
    using Num = std::decay_t<decltype(in["x"])>;
    Named<Num> out;
    out.emplace("distance2", hls::distance_squared(hls::Vec3<Num>{in["x"], in["y"], in["z"]},
                                                   hls::Vec3<Num>{in["ex"], in["ey"], in["ez"]}, af));
    return out;
  };
  calls["accumulator_distance"] = {distance, distance};
  // From the frame: two pixels against every STL entry.
  std::vector<Fixed> frame_distances;
  for (std::size_t p = 0; p < std::min<std::size_t>(records.size(), 2); ++p)
    for (const auto& entry : entries) {
      const auto& x = records[p * records.size() / 2].position;
      frame_inputs["accumulator_distance"].push_back(
          {{"x", x.x}, {"y", x.y}, {"z", x.z}, {"ex", entry.position.x}, {"ey", entry.position.y}, {"ez", entry.position.z}});
      frame_distances.push_back(hls::distance_squared(x, entry.position, af));
    }

  const Unit& address_unit = description.unit("rd_rom_address");
  if (address_unit.outputs[0].format.width != hls::address_width(static_cast<uint32_t>(prepared.table.entries.size())))
    throw std::logic_error("trace_units: the description's Rd table is not the frame's (" +
                           std::to_string(prepared.table.entries.size()) + " entries)");
  const hls::Format lower_format = address_unit.outputs[0].format, upper_format = address_unit.outputs[1].format;
  const hls::Format table_upper_format = description.unit("rd_rom_table").inputs[1].format;
  auto index_value = [](uint32_t index, const hls::Format& format) { return Fixed(index, format.width, 0, false); };
  calls["rd_rom_address"] = {
      [&](const Ports<Fixed>& in) {
        const auto a = fixed_rom.address_of(in["distance2"]);
        return Named<Fixed>{{"lower", index_value(a.lower, lower_format)}, {"upper", index_value(a.upper, upper_format)},
                            {"weight", a.weight}};
      },
      [&](const Ports<Traced>& in) {
        const auto rom = rd_rom<Traced>(prepared.table, k, f.rd_rom);
        const auto a = rom.address_of(in["distance2"]);
        // Ports are Traced values; an index becomes one of the same node.
        return Named<Traced>{{"lower", Traced(a.lower.node(), {a.lower.width(), 0, false})},
                             {"upper", Traced(a.upper.node(), {a.upper.width(), 0, false})}, {"weight", a.weight}};
      }};
  for (const Fixed& d2 : frame_distances) frame_inputs["rd_rom_address"].push_back({{"distance2", d2}});

  calls["rd_rom_table"] = {
      [&](const Ports<Fixed>& in) {
        Named<Fixed> out;
        add_rgb(out, "rd", fixed_rom.read(hls::RdAddress<Fixed, uint32_t>{static_cast<uint32_t>(in["lower"].raw()),
                                                                           static_cast<uint32_t>(in["upper"].raw()), in["weight"]}));
        return out;
      },
      [&](const Ports<Traced>& in) {
        const auto rom = rd_rom<Traced>(prepared.table, k, f.rd_rom);
        const hls::RdAddress<Traced, hls::TracedIndex> a{hls::TracedIndex(in["lower"].node(), in["lower"].shape().width),
                                                         hls::TracedIndex(in["upper"].node(), in["upper"].shape().width),
                                                         in["weight"]};
        Named<Traced> out;
        add_rgb(out, "rd", rom.read(a));
        return out;
      }};
  for (const Fixed& d2 : frame_distances) {
    const auto a = fixed_rom.address_of(d2);
    frame_inputs["rd_rom_table"].push_back(
        {{"lower", index_value(a.lower, lower_format)}, {"upper", index_value(a.upper, table_upper_format)}, {"weight", a.weight}});
  }

  auto mac = [&](const auto& in) {
    using Num = std::decay_t<decltype(in["b_r"])>;
    hls::Rgb<Num> b{in["b_r"], in["b_g"], in["b_b"]};
    hls::multiply_accumulate(b, hls::Rgb<Num>{in["flux_r"], in["flux_g"], in["flux_b"]},
                             hls::Rgb<Num>{in["rd_r"], in["rd_g"], in["rd_b"]}, af);
    Named<Num> out;
    add_rgb(out, "b", b);
    return out;
  };
  calls["accumulator_mac"] = {mac, mac};
  // From the frame: the running sums of one pixel over the whole STL as if every entry were kept.
  if (!records.empty()) {
    const hls::PixelRecord<Fixed>& pixel = records[records.size() / 2];
    const Fixed zero = hls::constant<Fixed>(0.0, af.sum), unit = hls::constant<Fixed>(1.0, f.compactor.flux);
    hls::Rgb<Fixed> b{zero, zero, zero};
    for (const auto& e : entries) {
      const hls::Rgb<Fixed> rd = fixed_rom.lookup(hls::distance_squared(pixel.position, e.position, af));
      Named<Fixed> in;
      add_rgb(in, "b", b), add_rgb(in, "flux", hls::Rgb<Fixed>{unit, unit, unit}), add_rgb(in, "rd", rd);
      frame_inputs["accumulator_mac"].push_back(in);
      hls::multiply_accumulate(b, hls::Rgb<Fixed>{unit, unit, unit}, rd, af);
    }
  }

  // Accumulator output stage: L_sss = Ft(cos phi) / pi * scale * B.
  auto output = [&](const auto& in, const auto& config) {
    using Num = std::decay_t<decltype(in["b_r"])>;
    Named<Num> out;
    add_rgb(out, "l", hls::subsurface_output(hls::Rgb<Num>{in["b_r"], in["b_g"], in["b_b"]}, in["cos_phi"], config));
    return out;
  };
  const auto fixed_output = accumulator_config<Fixed>(scene, k, af);
  calls["accumulator_output"] = {[&](const Ports<Fixed>& in) { return output(in, fixed_output); },
                                 [&](const Ports<Traced>& in) { return output(in, accumulator_config<Traced>(scene, k, af)); }};

  std::mt19937_64 rng(seed);
  std::vector<TracedUnit> units;
  for (const Unit& unit : description.units) {
    const auto call = calls.find(unit.name);
    if (call == calls.end()) throw std::logic_error("trace_units: no kernel call for unit '" + unit.name + "'");
    units.push_back(make_unit(unit, call->second, frame_inputs[unit.name], random_vectors, rng));
  }
  return units;
}

}  // namespace sss
