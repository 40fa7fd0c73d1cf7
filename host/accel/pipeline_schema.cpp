#include "host/accel/pipeline_schema.h"

#include "hls/pipeline/schedule.h"

namespace sss {
namespace {

using hls::pipeline::Field;

nlohmann::json fields_json(const std::vector<Field>& fields) {
  nlohmann::json out = nlohmann::json::array();
  for (const Field& f : fields) {
    nlohmann::json field = {{"name", f.name}, {"width", f.format.width}, {"frac", f.format.frac}, {"signed", f.format.is_signed}};
    if (!f.origin.empty()) field["origin"] = f.origin;
    out.push_back(field);
  }
  return out;
}

}  // namespace

nlohmann::json pipeline_schema(const hls::pipeline::Description& d, const TopSizes& top) {
  nlohmann::json records = nlohmann::json::array(), units = nlohmann::json::array(), kernels = nlohmann::json::object();
  for (const auto& r : d.records) records.push_back({{"name", r.name}, {"description", r.description}, {"fields", fields_json(r.fields)}});
  for (const auto& u : d.units)
    units.push_back({{"name", u.name}, {"kernel", u.kernel}, {"stage", hls::pipeline::stage_name(u.stage)},
                     {"description", u.description}, {"inputs", fields_json(u.inputs)}, {"outputs", fields_json(u.outputs)}});
  for (const auto& [kernel, names] : d.kernels) kernels[kernel] = names;
  nlohmann::json phases = nlohmann::json::array();
  for (const hls::pipeline::Phase& p : hls::pipeline::top_phases())
    phases.push_back({{"name", p.name}, {"pass", p.pass}, {"per_group", p.per_group}, {"needs_entries", p.needs_entries},
                      {"constant", p.constant}, {"per_stl", p.per_stl}, {"per_pixel", p.per_pixel},
                      {"per_entry_slot", p.per_entry_slot}, {"latency_of", p.latency_of}});
  // slots_for_lane_latency as data: the smallest power of two >= max(minimum, latency + margin).
  const nlohmann::json slots_rule = {{"minimum", hls::pipeline::kMinimumSlots}, {"latency_margin", hls::pipeline::kSlotLatencyMargin}};
  return {{"schema", "sss-pipeline"},
          {"version", kPipelineSchemaVersion},
          {"records", records},
          {"units", units},
          {"kernels", kernels},
          {"asl_write_enable", d.asl_write_enable},
          {"top", {{"lanes", top.lanes}, {"asl_depth", top.asl_depth}, {"asl_capacity", top.asl_capacity}, {"slots_rule", slots_rule}}},
          {"cycle_model", {{"phases", phases}}}};
}

}  // namespace sss
