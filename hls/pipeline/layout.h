// The fields of every record that flows between the units (hls/kernels/records.h), named, with
// their formats and their origin: the one list from which the golden vectors, the tracing front
// end, the pipeline description (hls/pipeline/description.h) and, through its schema, the top
// level take a record's layout. A field's order here is its order on a bus (element 0 in the
// most significant bits, as XLS packs a tuple) and in a vector file.
//
// visit_fields(record, formats, visit) calls visit(name, member, format, origin) for each field,
// `member` a reference into the record (const when the record is). `origin` says where the top
// level takes the field from: "host" (it arrives on one of the top's input streams), a record's
// name (the same-named field of that record, carried past the units in between), or a unit's name
// (the same-named output of that unit).
#pragma once

#include "hls/kernels/formats.h"
#include "hls/kernels/records.h"

#include <type_traits>
#include <vector>

namespace hls {

template <class T, template <class> class Record>
inline constexpr bool is_record = false;
template <class Num, template <class> class Record>
inline constexpr bool is_record<Record<Num>, Record> = true;
template <class T, template <class> class Record>
concept RecordOf = is_record<std::remove_const_t<T>, Record>;

// Sampling Target List entry: what the host streams into pass 1 (besides the coverage of the lights).
template <RecordOf<StlEntry> Entry, class Visit>
void visit_fields(Entry& e, const KernelFormats& f, Visit&& visit) {
  visit("x", e.position.x, f.sampler.position, "host");
  visit("y", e.position.y, f.sampler.position, "host");
  visit("z", e.position.z, f.sampler.position, "host");
  visit("nx", e.normal.x, f.sampler.normal, "host");
  visit("ny", e.normal.y, f.sampler.normal, "host");
  visit("nz", e.normal.z, f.sampler.normal, "host");
  visit("area", e.area, f.compactor.area, "host");
}

// The sampler's sample: E from the sampler, the rest carried from the STL entry.
template <RecordOf<IrradianceSample> Sample, class Visit>
void visit_fields(Sample& s, const KernelFormats& f, Visit&& visit) {
  visit("x", s.position.x, f.sampler.position, "stl");
  visit("y", s.position.y, f.sampler.position, "stl");
  visit("z", s.position.z, f.sampler.position, "stl");
  visit("e_r", s.irradiance.r, f.sampler.irradiance, "sampler");
  visit("e_g", s.irradiance.g, f.sampler.irradiance, "sampler");
  visit("e_b", s.irradiance.b, f.sampler.irradiance, "sampler");
  visit("area", s.area, f.compactor.area, "stl");
}

// An ASL word: what the compactor computes, plus the position carried from the STL entry.
template <RecordOf<AslEntry> Entry, class Visit>
void visit_fields(Entry& e, const KernelFormats& f, Visit&& visit) {
  visit("x", e.position.x, f.sampler.position, "stl");
  visit("y", e.position.y, f.sampler.position, "stl");
  visit("z", e.position.z, f.sampler.position, "stl");
  visit("flux_r", e.flux.r, f.compactor.flux, "compactor");
  visit("flux_g", e.flux.g, f.compactor.flux, "compactor");
  visit("flux_b", e.flux.b, f.compactor.flux, "compactor");
}

// A pixel record: what the host streams into pass 2.
template <RecordOf<PixelRecord> Pixel, class Visit>
void visit_fields(Pixel& p, const KernelFormats& f, Visit&& visit) {
  visit("x", p.position.x, f.accumulator.position, "host");
  visit("y", p.position.y, f.accumulator.position, "host");
  visit("z", p.position.z, f.accumulator.position, "host");
  visit("cos_phi", p.cos_phi, f.accumulator.cos, "host");
}

// The values of a record's fields, in layout order.
template <class Num, class Record>
std::vector<Num> field_values(const Record& record, const KernelFormats& f) {
  std::vector<Num> values;
  visit_fields(record, f, [&](const char*, const Num& member, const Format&, const char*) { values.push_back(member); });
  return values;
}

}  // namespace hls
