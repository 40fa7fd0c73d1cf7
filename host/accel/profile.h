// Precision profiles: every width, range and capacity of the fixed-point datapath in one JSON
// file (data/profiles/NAME.json), and the saturation counters of its quantisation points.
#pragma once

#include "hls/kernels/formats.h"

#include <nlohmann/json.hpp>

#include <deque>
#include <memory>
#include <string>
#include <vector>

namespace sss {

struct Profile {
  std::string name;
  std::string description;
  std::string path;
  std::string source_text;  // the file as read, so that a cached result can tell it changed
  hls::KernelFormats formats;
  // The hardware's memories and parallelism: a scene asking for more is refused.
  int stl_depth = 2048;
  int asl_depth = 2048;
  int table_depth = 1024;
  int max_lights = 8;
  int lanes = 1;

  // One counter per quantisation point, named "kernel.signal", in profile order.
  std::vector<std::string> counter_names;
  std::deque<hls::SaturationCounter> counters;

  Profile() = default;
  Profile(const Profile&) = delete;
  Profile& operator=(const Profile&) = delete;

  void reset_counters();
  // {"sampler": {"total": N, "signals": {"irradiance": n, ...}}, ...}: every kernel, and the
  // signals that saturated.
  nlohmann::json saturation_report() const;
  uint64_t total_saturations() const;
};

// A profile name (data/profiles/NAME.json) or a path to a JSON file. Throws std::runtime_error
// naming the file and the field.
std::unique_ptr<Profile> load_profile(const std::string& name_or_path);
std::vector<std::string> profile_names();

}  // namespace sss
