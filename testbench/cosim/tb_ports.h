// Bit-level access to a Verilator model's ports for the co-simulation benches: records packed
// as XLS packs a channel's tuple (element 0 in the most significant bits), and the arguments the
// benches share.
#pragma once

#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <istream>
#include <random>
#include <sstream>
#include <string>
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

// One rising and one falling clock edge of a Verilator model.
template <class Model>
void clock_cycle(Model& model) {
  model.clk = 1;
  model.eval();
  model.clk = 0;
  model.eval();
}

// The arguments both benches share: VECTORS P_VALID P_READY SEED RESET_CYCLE, then `extra` more.
struct BenchArguments {
  std::string vectors;  // a vector set
  double p_valid = 1.0, p_ready = 1.0;  // chance of a valid input, of a ready output, each cycle
  std::mt19937_64 rng;
  long reset_cycle = -1;                // -1: no reset
};
inline void parse_bench_arguments(int argc, char** argv, int extra, const char* usage, BenchArguments& args) {
  if (argc != 6 + extra) {
    std::fprintf(stderr, "usage: %s %s\n", argv[0], usage);
    std::exit(2);
  }
  args.vectors = argv[1];
  args.p_valid = std::atof(argv[2]);
  args.p_ready = std::atof(argv[3]);
  args.rng.seed(std::strtoull(argv[4], nullptr, 10));
  args.reset_cycle = std::atol(argv[5]);
}

}  // namespace tb
