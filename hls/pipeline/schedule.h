// How the top level sequences a frame, and the cycle model that follows from it.
//
// Pass 1 streams the STL through the sampler and the compactor, an entry a cycle. Pass 2 takes
// the pixels in groups of lanes x slots: slot s of lane l holds pixel l * slots + s of the group.
// A group is loaded (a pixel a cycle), then every ASL entry is issued to each slot in turn (slots
// cycles an entry, every lane at once), so that a lane's loop of B through its chain carries
// `slots` pixels and still takes an item a cycle; then the lanes drain and the group streams
// through the shared output stage. Each pixel sums the entries in ASL order whatever the lanes
// and slots, so the C-simulation (hls/kernels/accumulator.h), which walks the groups and the
// issue order below, gives the same bits as the RTL for any of them.
//
// The cycle model is the phase table below, walked group by group (frame_cycles). The flow
// evaluates the same table (exported in the pipeline schema, docs/pipeline_schema.md) with the
// co-simulated unit latencies and checks it against the co-simulated frame of the top level.
#pragma once

#include <algorithm>
#include <array>
#include <cstddef>
#include <map>
#include <stdexcept>
#include <string>
#include <type_traits>
#include <utility>
#include <vector>

namespace hls::pipeline {

struct TopConfig {
  int lanes = 1;
  int slots = 1;  // a power of two, at least the lane's latency (slots_for_lane_latency)
  std::size_t group() const { return static_cast<std::size_t>(lanes) * static_cast<std::size_t>(slots); }
};

// A top level whose lanes and slots are fixed when the kernel is compiled, as they are when it is
// synthesised: the C-simulation can then unroll a group and keep its sums in registers.
template <int Lanes, int Slots>
struct FixedTopConfig {
  static constexpr int lanes = Lanes;
  static constexpr int slots = Slots;
  static constexpr std::size_t group() { return static_cast<std::size_t>(Lanes) * Slots; }
};

template <class Config>
inline constexpr bool kFixedAtCompileTime = requires { std::integral_constant<std::size_t, Config::group()>{}; };

// Storage for one value per pixel of a group: an array when the group's size is fixed.
template <class T, class Config>
auto group_storage(const Config& config) {
  if constexpr (kFixedAtCompileTime<Config>)
    return std::array<T, Config::group()>{};
  else
    return std::vector<T>(config.group());
}

// The slots a lane needs: B of a pixel comes back `lane_cycles` after it was issued (the lane's
// registered stages plus the flopped input of each unit); the loop around it adds the lane's copy
// of the item, the register that returns the credit, the credit counter, and a cycle to spare; a
// power of two so that an index within a group splits into lane and slot bits; at least 4.
constexpr int kMinimumSlots = 4;
constexpr int kSlotLatencyMargin = 4;
inline int slots_for_lane_latency(int lane_cycles) {
  int slots = kMinimumSlots;
  while (slots < lane_cycles + kSlotLatencyMargin) slots *= 2;
  return slots;
}

// Calls visit(first, count) for each group of consecutive pixels the top processes together.
template <class Config, class Visit>
void for_each_group(std::size_t pixels, const Config& config, Visit&& visit) {
  for (std::size_t first = 0; first < pixels; first += config.group())
    visit(first, std::min(config.group(), pixels - first));
}

// f(0), f(1), ..., f(N - 1), written out.
template <int N, class F>
[[gnu::always_inline]] inline void unrolled(F&& f) {
  [&]<int... I>(std::integer_sequence<int, I...>) __attribute__((always_inline)) { (f(I), ...); }(std::make_integer_sequence<int, N>{});
}

// The (slot, lane) pairs of a group in issue order: slot by slot, every lane at once; unrolled
// when the group is fixed at compile time, so that the C-simulation keeps its sums in registers.
template <class Config, class Visit>
[[gnu::always_inline]] inline void for_each_slot_lane(const Config& config, Visit&& visit) {
  if constexpr (kFixedAtCompileTime<Config>) {
    unrolled<Config::slots>([&](int slot) __attribute__((always_inline)) {
      unrolled<Config::lanes>([&](int lane) __attribute__((always_inline)) { visit(slot, lane); });
    });
  } else {
    for (int slot = 0; slot < config.slots; ++slot)
      for (int lane = 0; lane < config.lanes; ++lane) visit(slot, lane);
  }
}

// The order in which the top issues (entry, pixel of the group) pairs within a group: entry by
// entry, slot by slot, every lane at once. Pixels beyond `count` (a short last group) are skipped.
template <class Config, class Visit>
void for_each_issue(std::size_t count, std::size_t entries, const Config& config, Visit&& visit) {
  for (std::size_t entry = 0; entry < entries; ++entry)
    for_each_slot_lane(config, [&](int slot, int lane) __attribute__((always_inline)) {
      const std::size_t pixel = static_cast<std::size_t>(lane) * config.slots + slot;
      if (pixel < count) visit(entry, pixel);
    });
}

// One phase of the top's sequence: its cycles are
//   constant + per_stl * STL + per_pixel * pixels of the group + per_entry_slot * ASL * slots
//   + the summed latencies of `latency_of`,
// once per frame or once per group, and only when the ASL is not empty if `needs_entries`.
struct Phase {
  std::string name;
  bool per_group = false;
  bool needs_entries = false;
  long constant = 0;
  long per_stl = 0;
  long per_pixel = 0;
  long per_entry_slot = 0;
  std::vector<std::string> latency_of;  // unit names; "lane" stands for every lane unit
  std::string pass;                     // "pass1" or "pass2"
};

// The top level's states (scripts/flow/top.py, module sss_top), as phases.
inline std::vector<Phase> top_phases() {
  return {
      // The top's copies of the reset, then the STL streams through, then the last entry leaves
      // the compactor (taken from the sampler through two registers); two cycles hand over.
      {"stream_stl", false, false, 5, 1, 0, 0, {"sampler", "compactor"}, "pass1"},
      // LOAD: a pixel a cycle, and the cycle that sees the group complete.
      {"load", true, false, 1, 0, 1, 0, {}, "pass2"},
      // FETCH: the first ASL word is read; FETCH_AHEAD: it is taken, and the second one read.
      {"fetch", true, false, 2, 0, 0, 0, {}, "pass2"},
      // ACCUMULATE: every entry to every slot.
      {"accumulate", true, true, 0, 0, 0, 1, {}, "pass2"},
      // DRAIN: the last item reaches the lanes (their copies of it) and leaves their chain, and its
      // credit returns (through a register) to the counter.
      {"drain", true, true, 3, 0, 0, 0, {"lane"}, "pass2"},
      // OUTPUT: a pixel a cycle into the output stage, and the cycle that sees the group done.
      {"output", true, false, 1, 0, 1, 0, {}, "pass2"},
      // The last pixel reaches the output stage (OUTPUT_READ_CYCLES in scripts/flow/top.py) and
      // leaves it.
      {"last_output", false, false, 3, 0, 0, 0, {"accumulator_output"}, "pass2"},
  };
}

struct FrameCounts {
  long stl = 0;
  long asl = 0;
  long pixels = 0;
};

struct FrameCycles {
  long pass1 = 0;
  long pass2 = 0;
  long total() const { return pass1 + pass2; }
};

// The cycles of one frame: the phase table walked group by group. `latency` holds each unit's
// latency in cycles; `lane_units` names the units of one lane.
inline FrameCycles frame_cycles(const std::vector<Phase>& phases, const std::map<std::string, long>& latency,
                                const std::vector<std::string>& lane_units, const FrameCounts& counts,
                                const TopConfig& config) {
  auto latency_of = [&](const std::string& unit) {
    const auto it = latency.find(unit);
    if (it == latency.end()) throw std::invalid_argument("cycle model: no latency for unit '" + unit + "'");
    return it->second;
  };
  auto cycles = [&](const Phase& phase, long group_pixels) {
    if (phase.needs_entries && counts.asl == 0) return 0L;
    long c = phase.constant + phase.per_stl * counts.stl + phase.per_pixel * group_pixels +
             phase.per_entry_slot * counts.asl * config.slots;
    for (const std::string& unit : phase.latency_of)
      if (unit == "lane")
        for (const std::string& lane_unit : lane_units) c += latency_of(lane_unit);
      else
        c += latency_of(unit);
    return c;
  };
  FrameCycles result;
  for (const Phase& phase : phases) {
    long& pass = phase.pass == "pass1" ? result.pass1 : result.pass2;
    if (!phase.per_group) {
      pass += cycles(phase, 0);
      continue;
    }
    for_each_group(static_cast<std::size_t>(counts.pixels), config,
                   [&](std::size_t, std::size_t count) { pass += cycles(phase, static_cast<long>(count)); });
  }
  return result;
}

}  // namespace hls::pipeline
