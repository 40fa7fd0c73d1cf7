// Bit-level access to a Verilator model's ports for the co-simulation benches: records packed
// as XLS packs a channel's tuple (element 0 in the most significant bits), the clock with its
// optional waveform, the field-by-field mismatch report, and the arguments the benches share.
#pragma once

#include "host/support/vector_set.h"
#include "verilated.h"

#ifdef TB_TRACE
#include "verilated_fst_c.h"
#endif

#include <nlohmann/json.hpp>

#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <istream>
#include <random>
#include <sstream>
#include <string>
#include <memory>
#include <type_traits>
#include <vector>

namespace tb {

using Words = std::vector<uint32_t>;  // a bit vector, bit 0 = LSB of word 0

// Tuple fields packed as XLS packs a channel's tuple: element 0 in the most significant bits.
inline Words pack(const std::vector<int>& widths, const std::vector<uint64_t>& values) {
  int total = 0;
  for (int w : widths) total += w;
  Words words((total + 31) / 32 + 1, 0u);
  int position = total;
  for (std::size_t f = 0; f < widths.size(); ++f) {
    position -= widths[f];
    for (int b = 0; b < widths[f]; ++b)
      if ((values[f] >> b) & 1u) words[(position + b) / 32] |= 1u << ((position + b) % 32);
  }
  return words;
}

inline std::vector<uint64_t> unpack(const std::vector<int>& widths, const Words& words) {
  int total = 0;
  for (int w : widths) total += w;
  std::vector<uint64_t> values;
  int position = total;
  for (int width : widths) {
    position -= width;
    uint64_t v = 0;
    for (int b = 0; b < width; ++b) v |= static_cast<uint64_t>((words[(position + b) / 32] >> ((position + b) % 32)) & 1u) << b;
    values.push_back(v);
  }
  return values;
}

template <class Port>
void set_port(Port& port, const Words& words) {
  if constexpr (std::is_integral_v<Port>) {
    port = static_cast<Port>(static_cast<uint64_t>(words[0]) | (words.size() > 1 ? static_cast<uint64_t>(words[1]) << 32 : 0));
  } else {
    for (std::size_t i = 0; i < sizeof(port.m_storage) / sizeof(port.m_storage[0]); ++i) port.m_storage[i] = words[i];
  }
}

template <class Port>
Words get_port(const Port& port) {
  if constexpr (std::is_integral_v<Port>) {
    const uint64_t v = port;
    return {static_cast<uint32_t>(v), static_cast<uint32_t>(v >> 32), 0u};
  } else {
    Words words(port.m_storage, port.m_storage + sizeof(port.m_storage) / sizeof(port.m_storage[0]));
    words.push_back(0u);
    return words;
  }
}

// The model's clock, and its waveform when the bench is built with -DTB_TRACE (Verilator
// --trace-fst): an FST file of the bench cycles [first, last]. The normal build has no tracing
// at all, so a run without a waveform costs nothing. Times are 5 units apart: the settled inputs
// (clk low) at 10 n, the rising edge at 10 n + 5, so an input is seen before the edge takes it.
template <class Model>
class Clock {
 public:
  Clock(Model& model, CData& clk) : model_(model), clk_(clk) {}
  // Evaluates the inputs the bench has just driven (a ready may depend on a valid).
  void settle() {
    model_.eval();
    dump();
  }
  // One rising edge (dumped) and one falling edge (shown by the next settle).
  void tick() {
    clk_ = 1;
    model_.eval();
    dump();
    clk_ = 0;
    model_.eval();
  }
  // Dump the waveform while the bench's cycle is within the window.
  void at_cycle(long cycle) { dumping_ = cycle >= first_ && cycle <= last_; }
  long time() const { return time_; }
  void open_waveform(const std::string& path, long first, long last) {
#ifdef TB_TRACE
    Verilated::traceEverOn(true);
    fst_ = std::make_unique<VerilatedFstC>();
    model_.trace(fst_.get(), 99);
    fst_->open(path.c_str());
    first_ = first, last_ = last;
#else
    (void)path, (void)first, (void)last;
    std::fprintf(stderr, "this bench was built without -DTB_TRACE (--trace-fst): no waveform\n");
    std::exit(2);
#endif
  }
  void close() {
#ifdef TB_TRACE
    if (fst_) fst_->close();
#endif
  }

 private:
  void dump() {
#ifdef TB_TRACE
    if (fst_ && dumping_) fst_->dump(static_cast<uint64_t>(time_));
#endif
    time_ += 5;
  }
  Model& model_;
  CData& clk_;
  long time_ = 0, first_ = 0, last_ = -1;
  bool dumping_ = false;
#ifdef TB_TRACE
  std::unique_ptr<VerilatedFstC> fst_;
#endif
};

// A field's format as "s<integer bits>.<fraction bits>" (u: unsigned; the integer bits include
// the sign), e.g. s4.20 is a signed 24-bit word with 20 fraction bits.
inline std::string format_name(const sss::VectorField& f) {
  return (f.is_signed ? "s" : "u") + std::to_string(f.width - f.frac) + "." + std::to_string(f.frac);
}

inline double real_value(const sss::VectorField& f, uint64_t raw) {
  const bool negative = f.is_signed && f.width < 64 && ((raw >> (f.width - 1)) & 1u);
  const double integer = negative ? static_cast<double>(static_cast<int64_t>(raw) - (int64_t{1} << f.width)) : static_cast<double>(raw);
  return std::ldexp(integer, -f.frac);
}

inline std::string hex_word(const sss::VectorField& f, uint64_t raw) {
  char text[24];
  std::snprintf(text, sizeof text, "0x%0*llx", (f.width + 3) / 4, static_cast<unsigned long long>(raw));
  return text;
}

// The first mismatch of a run, field by field: what a bench prints and reports. `vector` is the
// record's index in its stream; `what` says what went wrong when there is no received record.
struct Mismatch {
  long vector = -1, cycle = -1, fst_time = -1;
  std::string what;
  nlohmann::json fields = nlohmann::json::array();
  nlohmann::json to_json() const {
    return {{"vector", vector}, {"cycle", cycle}, {"fst_time", fst_time}, {"what", what}, {"fields", fields}};
  }
};

// Compares a received record with the expected one; on a difference fills `report` (the first
// mismatch only) and prints the differing fields, e.g.
//   b0 s4.20: expected 0x013a92 (1.2288) received 0x013a93 (1.22881)
inline bool same_record(const std::vector<sss::VectorField>& fields, const std::vector<uint64_t>& expected,
                        const std::vector<uint64_t>& received, const char* label, long vector, long cycle, long fst_time,
                        std::size_t mismatches_so_far, Mismatch& report) {
  if (expected == received) return true;
  std::string line;
  nlohmann::json described = nlohmann::json::array();
  for (std::size_t i = 0; i < fields.size(); ++i) {
    const sss::VectorField& f = fields[i];
    const bool differs = expected[i] != received[i];
    char text[256];
    std::snprintf(text, sizeof text, "%s %s: expected %s (%.6g) received %s (%.6g)", f.name.c_str(), format_name(f).c_str(),
                  hex_word(f, expected[i]).c_str(), real_value(f, expected[i]), hex_word(f, received[i]).c_str(),
                  real_value(f, received[i]));
    if (differs) line += std::string(line.empty() ? "" : "; ") + text;
    described.push_back({{"name", f.name}, {"format", format_name(f)}, {"differs", differs},
                         {"expected", hex_word(f, expected[i])}, {"received", hex_word(f, received[i])},
                         {"expected_value", real_value(f, expected[i])}, {"received_value", real_value(f, received[i])}});
  }
  if (mismatches_so_far < 5)
    std::fprintf(stderr, "mismatch: %s %ld at cycle %ld (waveform time %ld): %s\n", label, vector, cycle, fst_time, line.c_str());
  if (report.cycle < 0) {
    report.vector = vector, report.cycle = cycle, report.fst_time = fst_time;
    report.what = "fields differ";
    report.fields = described;
  }
  return false;
}

// A mismatch without a record to compare (an output nobody asked for, or one that never came).
inline void missing_record(const std::string& what, long vector, long cycle, long fst_time, std::size_t mismatches_so_far,
                           Mismatch& report) {
  if (mismatches_so_far < 5) std::fprintf(stderr, "mismatch: %s (vector %ld, cycle %ld)\n", what.c_str(), vector, cycle);
  if (report.cycle < 0) report.vector = vector, report.cycle = cycle, report.fst_time = fst_time, report.what = what;
}

// The arguments both benches share: VECTORS P_VALID P_READY SEED RESET_CYCLE, then `extra` more,
// then optionally --fst FILE FIRST LAST (a waveform of those bench cycles; a -DTB_TRACE build).
struct BenchArguments {
  std::string vectors;  // a vector set
  double p_valid = 1.0, p_ready = 1.0;  // chance of a valid input, of a ready output, each cycle
  std::mt19937_64 rng;
  long reset_cycle = -1;                // -1: no reset
  std::string fst;                      // empty: no waveform
  long fst_first = 0, fst_last = -1;
};
// After the positional arguments: --fst FILE FIRST_CYCLE LAST_CYCLE (a waveform of those cycles)
// and --x-seed N: every register and memory starts from random bits drawn from seed N instead of
// zero (the benches are built with --x-initial unique --x-assign unique), so a design that uses
// a value it never reset, or an X assignment, differs from the C-simulation. Called before the
// model is constructed.
inline void parse_bench_arguments(int argc, char** argv, int extra, const char* usage, BenchArguments& args) {
  const int plain = 6 + extra;
  const auto fail = [&] {
    std::fprintf(stderr, "usage: %s %s [--fst FILE FIRST_CYCLE LAST_CYCLE] [--x-seed N]\n", argv[0], usage);
    std::exit(2);
  };
  if (argc < plain) fail();
  for (int i = plain; i < argc;) {
    const std::string option = argv[i];
    if (option == "--fst" && i + 3 < argc) {
      args.fst = argv[i + 1];
      args.fst_first = std::atol(argv[i + 2]);
      args.fst_last = std::atol(argv[i + 3]);
      i += 4;
    } else if (option == "--x-seed" && i + 1 < argc) {
      Verilated::randReset(2);
      Verilated::randSeed(static_cast<int>(std::strtol(argv[i + 1], nullptr, 10)));
      i += 2;
    } else {
      fail();
    }
  }
  args.vectors = argv[1];
  args.p_valid = std::atof(argv[2]);
  args.p_ready = std::atof(argv[3]);
  args.rng.seed(std::strtoull(argv[4], nullptr, 10));
  args.reset_cycle = std::atol(argv[5]);
}

}  // namespace tb
