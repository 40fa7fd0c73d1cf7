// The hardware pipeline in one place: its records, its units (the blocks the HLS flow builds, each
// one kernel function's datapath) with their ports, formats and roles, how the units make the
// design card's four kernels and one accumulator lane, and where every unit input comes from.
// The tracing front end (host/flow/traced_units.cpp), the golden vectors (host/accel), the cycle
// model (hls/pipeline/schedule.h) and, through the exported schema (docs/pipeline_schema.md), the
// Python flow and the generated top level all read this; nothing else lists a port.
//
//   pass 1:  stl -> sampler -> compactor -> asl (a RAM; compactor.keep is its write enable)
//   pass 2:  pixel + asl -> [accumulator_distance -> rd_rom_address -> rd_rom_table ->
//            accumulator_mac] x lanes (sum loops back) -> accumulator_output -> l_sss
#pragma once

#include "hls/kernels/formats.h"
#include "hls/pipeline/layout.h"
#include "hls/trace.h"

#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

namespace hls::pipeline {

// A field of a record or a port of a unit. `origin` (inputs and records only) is where the top
// level takes it from: "record.field" or "unit.output", or "host" for the top's input streams.
struct Field {
  std::string name;
  Format format;
  std::string origin;
};

struct Record {
  std::string name;
  std::string description;
  std::vector<Field> fields;
};

// Where a unit sits in the top level: once in pass 1, in every accumulator lane, or once after
// the lanes.
enum class Stage { Pass1, Lane, Output };
inline const char* stage_name(Stage s) { return s == Stage::Pass1 ? "pass1" : s == Stage::Lane ? "lane" : "output"; }

struct Unit {
  std::string name;
  std::string kernel;  // the design card's kernel it implements part of (hls/kernels/<kernel>.h)
  Stage stage;
  std::string description;  // what one call computes
  std::vector<Field> inputs;
  std::vector<Field> outputs;
};

// What the description depends on besides the formats: the frame's light count (the coverage
// fields) and the Rd table's size and interpolation (the address widths).
struct PipelineShape {
  int lights = 1;
  std::size_t table_entries = 1024;
  bool table_interpolated = false;  // the upper address is one more than the lower: a bit wider
};

struct Description {
  std::vector<Record> records;
  std::vector<Unit> units;  // pass 1, one lane's chain in order, the output stage
  // The design card's kernels as units (the Rd ROM's table is a unit of its own so that its
  // address comes from a register: a block RAM).
  std::vector<std::pair<std::string, std::vector<std::string>>> kernels;
  std::string asl_write_enable;  // "unit.output": which output gates the ASL write

  const Unit& unit(const std::string& name) const {
    for (const Unit& u : units)
      if (u.name == name) return u;
    throw std::logic_error("pipeline description: no unit '" + name + "'");
  }
  const Record& record(const std::string& name) const {
    for (const Record& r : records)
      if (r.name == name) return r;
    throw std::logic_error("pipeline description: no record '" + name + "'");
  }
  std::vector<std::string> units_of(Stage stage) const {
    std::vector<std::string> names;
    for (const Unit& u : units)
      if (u.stage == stage) names.push_back(u.name);
    return names;
  }
};

namespace detail {

inline Format word_format(int width) {
  Format f;
  f.width = width, f.frac = 0, f.is_signed = false;
  return f;
}

// A record's fields from its layout (hls/pipeline/layout.h), origins made "record.field".
template <template <class> class R>
std::vector<Field> layout_fields(const KernelFormats& f) {
  std::vector<Field> fields;
  R<float> probe{};
  visit_fields(probe, f, [&](const char* name, float&, const Format& format, const char* origin) {
    const std::string from = origin;
    fields.push_back({name, format, from == "host" ? from : from + "." + name});
  });
  return fields;
}

inline std::vector<Field> rgb_fields(const std::string& prefix, const Format& format, const std::string& origin) {
  std::vector<Field> fields;
  for (const char* c : {"_r", "_g", "_b"})
    fields.push_back({prefix + c, format, origin.empty() ? "" : origin + "." + prefix + c});
  return fields;
}

// The fields of `from` named in `names`, each taken from there.
inline std::vector<Field> taken_from(const Record& from, const std::vector<std::string>& names) {
  std::vector<Field> fields;
  for (const std::string& n : names) {
    bool found = false;
    for (const Field& field : from.fields)
      if (field.name == n) fields.push_back({n, field.format, from.name + "." + n}), found = true;
    if (!found) throw std::logic_error("pipeline description: record " + from.name + " has no field " + n);
  }
  return fields;
}

// The outputs of a unit as the inputs of the next one, same names.
inline std::vector<Field> outputs_of(const Unit& unit) {
  std::vector<Field> fields;
  for (const Field& o : unit.outputs) fields.push_back({o.name, o.format, unit.name + "." + o.name});
  return fields;
}

// The fields of `record` whose origin is `unit`, as that unit's outputs.
inline std::vector<Field> computed_by(const Record& record, const std::string& unit) {
  std::vector<Field> fields;
  for (const Field& field : record.fields)
    if (field.origin == unit + "." + field.name) fields.push_back({field.name, field.format, ""});
  return fields;
}

}  // namespace detail

// V_l of every light (hls/kernels/sampler.h), one field each.
inline std::vector<std::string> coverage_fields(int lights) {
  std::vector<std::string> names;
  for (int l = 0; l < lights; ++l) names.push_back("coverage" + std::to_string(l));
  return names;
}

inline Description describe_pipeline(const KernelFormats& f, const PipelineShape& shape) {
  using namespace detail;
  const AccumulatorFormats& af = f.accumulator;
  Description d;

  Record stl{"stl", "an STL entry (x_in, N_in, area) and the fraction of its area each light reaches, from the host",
             layout_fields<StlEntry>(f)};
  for (const std::string& v : coverage_fields(shape.lights)) stl.fields.push_back({v, f.sampler.coverage, "host"});
  const Record irradiance{"irradiance", "the sampler's sample: x_in, E(x_in) (eq. 3) and area",
                          layout_fields<IrradianceSample>(f)};
  const Record asl{"asl", "an ASL word: x_in and its flux E * area, written by pass 1, read by pass 2", layout_fields<AslEntry>(f)};
  const Record pixel{"pixel", "a pixel record (x_out, cos phi), from the host", layout_fields<PixelRecord>(f)};
  const Record sum{"sum", "a pixel's running B of eq. (2), looping through its lane", rgb_fields("b", af.sum, "accumulator_mac")};
  const Record l_sss{"l_sss", "a pixel's L_sss (eq. 1), normalised, to the host", rgb_fields("l", af.radiance, "accumulator_output")};
  d.records = {stl, irradiance, asl, pixel, sum, l_sss};

  std::vector<std::string> sampler_in = {"x", "y", "z", "nx", "ny", "nz"};
  for (const std::string& v : coverage_fields(shape.lights)) sampler_in.push_back(v);
  const Unit sampler{"sampler", "sampler", Stage::Pass1, "irradiance E of one STL entry from every light (eq. 3)",
                     taken_from(stl, sampler_in), computed_by(irradiance, "sampler")};
  std::vector<Field> compactor_out = {{"keep", word_format(1), ""}};
  for (const Field& field : computed_by(asl, "compactor")) compactor_out.push_back(field);
  const Unit compactor{"compactor", "compactor", Stage::Pass1, "keep flag and ASL word (E * area) of one irradiance sample",
                       irradiance.fields, compactor_out};

  std::vector<Field> distance_in = taken_from(pixel, {"x", "y", "z"});
  for (const char* axis : {"x", "y", "z"})
    distance_in.push_back({std::string("e") + axis, f.sampler.position, std::string("asl.") + axis});
  const Unit distance{"accumulator_distance", "accumulator", Stage::Lane, "the squared distance |x_out - x_in|^2 of one lane",
                      distance_in, {{"distance2", af.distance2, ""}}};
  const int address_bits = address_width(static_cast<uint32_t>(shape.table_entries));
  const Unit address{"rd_rom_address", "rd_rom", Stage::Lane, "the Rd ROM's address unit: r^2 to the word address by the mapping",
                     outputs_of(distance),
                     {{"lower", word_format(address_bits), ""},
                      {"upper", word_format(address_bits + (shape.table_interpolated ? 1 : 0)), ""},
                      {"weight", f.rd_rom.fraction, ""}}};
  // The table's upper port is wide enough for either address unit (zero-extended by the top).
  std::vector<Field> table_in = outputs_of(address);
  table_in[1].format = word_format(address_bits + 1);
  const Unit table{"rd_rom_table", "rd_rom", Stage::Lane, "the Rd ROM's table: the word(s) at an address, per channel",
                   table_in, rgb_fields("rd", f.rd_rom.entry, "")};
  std::vector<Field> mac_in = taken_from(sum, {"b_r", "b_g", "b_b"});
  for (const Field& field : taken_from(asl, {"flux_r", "flux_g", "flux_b"})) mac_in.push_back(field);
  for (const Field& field : outputs_of(table)) mac_in.push_back(field);
  const Unit mac{"accumulator_mac", "accumulator", Stage::Lane, "one lane's B += (E * area) * Rd (eq. 2)", mac_in,
                 computed_by(sum, "accumulator_mac")};
  std::vector<Field> output_in = taken_from(sum, {"b_r", "b_g", "b_b"});
  output_in.push_back(taken_from(pixel, {"cos_phi"})[0]);
  const Unit output{"accumulator_output", "accumulator", Stage::Output,
                    "the output scale Ft(cos phi) / pi * table scale * B (eq. 1)", output_in,
                    computed_by(l_sss, "accumulator_output")};
  d.units = {sampler, compactor, distance, address, table, mac, output};

  d.kernels = {{"sampler", {"sampler"}},
               {"compactor", {"compactor"}},
               {"rd_rom", {"rd_rom_address", "rd_rom_table"}},
               {"accumulator", {"accumulator_distance", "rd_rom_address", "rd_rom_table", "accumulator_mac", "accumulator_output"}}};
  d.asl_write_enable = "compactor.keep";
  return d;
}

}  // namespace hls::pipeline
