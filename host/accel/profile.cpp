#include "host/accel/profile.h"
#include "host/support/files.h"
#include "host/support/errors.h"
#include "host/support/install_paths.h"

#include "host/scene/material.h"

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <set>
#include <stdexcept>

namespace sss {
namespace {

using nlohmann::json;

// Every quantisation point of the kernels, as the JSON key "kernel.signal" and its Format.
std::vector<std::pair<std::string, hls::Format*>> format_fields(hls::KernelFormats& f) {
  hls::SamplerFormats& s = f.sampler;
  hls::RdRomFormats& r = f.rd_rom;
  hls::AccumulatorFormats& a = f.accumulator;
  return {
      {"sampler.position", &s.position},       {"sampler.normal", &s.normal},
      {"sampler.light_position", &s.light_position}, {"sampler.intensity", &s.intensity},
      {"sampler.distance2", &s.distance2},     {"sampler.inv_distance", &s.inv_distance},
      {"sampler.distance_ratio", &s.distance_ratio}, {"sampler.falloff", &s.falloff},
      {"sampler.cos", &s.cos},                 {"sampler.fresnel", &s.fresnel},
      {"sampler.weight", &s.weight},           {"sampler.light_term", &s.light_term},
      {"sampler.irradiance", &s.irradiance},   {"sampler.coverage", &s.coverage},
      {"sampler.rsqrt.estimate", &s.rsqrt.estimate},
      {"sampler.rsqrt.root", &s.rsqrt.root},   {"sampler.rsqrt.unity", &s.rsqrt.unity},
      {"sampler.rsqrt.result", &s.rsqrt.result},
      {"compactor.area", &f.compactor.area},   {"compactor.flux", &f.compactor.flux},
      {"rd_rom.radius", &r.radius},            {"rd_rom.address", &r.address},
      {"rd_rom.log_argument", &r.log_argument}, {"rd_rom.fraction", &r.fraction},
      {"rd_rom.entry", &r.entry},
      {"accumulator.position", &a.position},   {"accumulator.distance2", &a.distance2},
      {"accumulator.sum", &a.sum},             {"accumulator.sum_out", &a.sum_out},
      {"accumulator.channel_scale", &a.channel_scale}, {"accumulator.cos", &a.cos},
      {"accumulator.fresnel", &a.fresnel},     {"accumulator.radiance", &a.radiance},
  };
}

void require_known(const json& object, const std::set<std::string>& known, const std::string& where) {
  for (auto it = object.begin(); it != object.end(); ++it)
    if (!known.count(it.key())) throw InputError(where + ": unknown field '" + it.key() + "'");
}

int integer_in(const json& value, const std::string& where, int lo, int hi) {
  if (!value.is_number_integer() || value.get<long long>() < lo || value.get<long long>() > hi)
    throw InputError(where + ": expected an integer in [" + std::to_string(lo) + ", " + std::to_string(hi) + "]");
  return value.get<int>();
}

hls::Quantization parse_quantization(const json& value, const std::string& where) {
  const std::string name = value.get<std::string>();
  if (name == "truncate") return hls::Quantization::Truncate;
  if (name == "round") return hls::Quantization::RoundHalfUp;
  throw InputError(where + ": quantization '" + name + "' is not 'truncate' or 'round'");
}

hls::Overflow parse_overflow(const json& value, const std::string& where) {
  const std::string name = value.get<std::string>();
  if (name == "saturate") return hls::Overflow::Saturate;
  if (name == "wrap") return hls::Overflow::Wrap;
  throw InputError(where + ": overflow '" + name + "' is not 'saturate' or 'wrap'");
}

hls::Format parse_format(const json& value, const hls::Format& defaults, const std::string& where) {
  if (!value.is_object()) throw InputError(where + ": expected {\"int\", \"frac\", \"signed\"}");
  require_known(value, {"int", "frac", "signed", "quantization", "overflow"}, where);
  hls::Format format = defaults;
  if (!value.contains("int") || !value.contains("frac")) throw InputError(where + ": needs 'int' and 'frac'");
  const int int_bits = integer_in(value["int"], where + ".int", -64, 62);
  format.frac = integer_in(value["frac"], where + ".frac", -64, 124);
  format.width = int_bits + format.frac;
  if (format.width < 1 || format.width > hls::kMaxFixedWidth)
    throw InputError(where + ": int + frac = " + std::to_string(format.width) + " bits, must be in [1, " +
                             std::to_string(hls::kMaxFixedWidth) + "]");
  if (value.contains("signed")) format.is_signed = value["signed"].get<bool>();
  if (value.contains("quantization")) format.quantization = parse_quantization(value["quantization"], where);
  if (value.contains("overflow")) format.overflow = parse_overflow(value["overflow"], where);
  return format;
}

std::string profile_path(const std::string& name_or_path) {
  if (name_or_path.find('/') != std::string::npos || name_or_path.ends_with(".json")) return name_or_path;
  return data_dir() + "/profiles/" + name_or_path + ".json";
}

}  // namespace

std::vector<std::string> profile_names() {
  std::vector<std::string> names;
  for (const auto& entry : std::filesystem::directory_iterator(data_dir() + "/profiles"))
    if (entry.path().extension() == ".json") names.push_back(entry.path().stem().string());
  std::sort(names.begin(), names.end());
  return names;
}

std::unique_ptr<Profile> load_profile(const std::string& name_or_path) {
  const std::string path = profile_path(name_or_path);
  std::ifstream file(path);
  if (!file) {
    std::string known;
    for (const std::string& n : profile_names()) known += (known.empty() ? "" : ", ") + n;
    throw InputError(path + ": no such precision profile (known: " + known + ")");
  }
  const std::string text = read_text_file(path, kMaxJsonFileBytes, "precision profile");
  json root;
  try {
    root = json::parse(text);
  } catch (const json::parse_error& e) {
    throw InputError(path + ": not valid JSON: " + e.what());
  }
  auto profile = std::make_unique<Profile>();
  profile->path = path;
  profile->source_text = text;
  try {
    require_known(root, {"name", "description", "hardware", "defaults", "rsqrt", "formats"}, path);
    profile->name = root.value("name", std::filesystem::path(path).stem().string());
    profile->description = root.value("description", "");
    if (root.contains("hardware")) {
      const json& h = root["hardware"];
      require_known(h, {"stl_depth", "asl_depth", "table_depth", "max_lights", "lanes"}, path + ": hardware");
      if (h.contains("stl_depth")) profile->stl_depth = integer_in(h["stl_depth"], path + ": hardware.stl_depth", 1, 1 << 24);
      if (h.contains("asl_depth")) profile->asl_depth = integer_in(h["asl_depth"], path + ": hardware.asl_depth", 1, 1 << 24);
      if (h.contains("table_depth")) profile->table_depth = integer_in(h["table_depth"], path + ": hardware.table_depth", 1, 1 << 20);
      if (h.contains("max_lights")) profile->max_lights = integer_in(h["max_lights"], path + ": hardware.max_lights", 1, 1024);
      if (h.contains("lanes")) profile->lanes = integer_in(h["lanes"], path + ": hardware.lanes", 1, 1024);
    }
    hls::Format defaults;
    if (root.contains("defaults")) {
      const json& d = root["defaults"];
      require_known(d, {"quantization", "overflow"}, path + ": defaults");
      if (d.contains("quantization")) defaults.quantization = parse_quantization(d["quantization"], path + ": defaults");
      if (d.contains("overflow")) defaults.overflow = parse_overflow(d["overflow"], path + ": defaults");
    }
    if (root.contains("rsqrt")) {
      const json& r = root["rsqrt"];
      hls::RsqrtConfig& c = profile->formats.sampler.rsqrt;
      require_known(r, {"seed_mantissa_bits", "first_exponent", "octaves", "newton_steps"}, path + ": rsqrt");
      if (r.contains("seed_mantissa_bits")) c.seed_mantissa_bits = integer_in(r["seed_mantissa_bits"], path + ": rsqrt.seed_mantissa_bits", 0, 12);
      if (r.contains("first_exponent")) c.first_exponent = integer_in(r["first_exponent"], path + ": rsqrt.first_exponent", -60, 60);
      if (r.contains("octaves")) c.octaves = integer_in(r["octaves"], path + ": rsqrt.octaves", 1, 120);
      if (r.contains("newton_steps")) c.newton_steps = integer_in(r["newton_steps"], path + ": rsqrt.newton_steps", 0, 8);
    }
    if (!root.contains("formats") || !root["formats"].is_object()) throw InputError(path + ": needs an object 'formats'");
    const json& formats = root["formats"];
    const auto fields = format_fields(profile->formats);
    std::set<std::string> known;
    for (const auto& [key, format] : fields) known.insert(key);
    require_known(formats, known, path + ": formats");
    for (const auto& [key, format] : fields) {
      if (!formats.contains(key)) throw InputError(path + ": formats: missing '" + key + "'");
      *format = parse_format(formats[key], defaults, path + ": formats." + key);
      profile->counter_names.push_back(key);
      format->counter = &profile->counters.emplace_back();
    }
  } catch (const json::exception& e) {
    throw InputError(path + ": " + e.what());
  }
  return profile;
}

void Profile::reset_counters() {
  for (hls::SaturationCounter& c : counters) c.events = 0;
}

uint64_t Profile::total_saturations() const {
  uint64_t total = 0;
  for (const hls::SaturationCounter& c : counters) total += c.events;
  return total;
}

json Profile::saturation_report() const {
  json report = json::object();
  for (const char* kernel : {"sampler", "compactor", "rd_rom", "accumulator"})
    report[kernel] = {{"total", 0}, {"signals", json::object()}};
  for (std::size_t i = 0; i < counters.size(); ++i) {
    const std::string& name = counter_names[i];
    const std::string kernel = name.substr(0, name.find('.'));
    const uint64_t events = counters[i].events;
    report[kernel]["total"] = report[kernel]["total"].get<uint64_t>() + events;
    if (events) report[kernel]["signals"][name.substr(kernel.size() + 1)] = events;
  }
  return report;
}

}  // namespace sss
