// Co-simulation bench for one XLS-generated streaming kernel (a proc with ready/valid channels
// TB_IN and TB_OUT): replays test vectors whose expected outputs come from the C-simulation,
// with random valid gaps on the input, random backpressure on the output and, optionally, a
// reset in the middle of the stream, and compares every output bit for bit.
//
// Built per kernel with -DTB_TOP=V<kernel> -DTB_HDR='"V<kernel>.h"' -DTB_IN=<kernel>_in
// -DTB_OUT=<kernel>_out. Usage: tb VECTORS P_VALID P_READY SEED RESET_CYCLE(-1: none)
// Prints one JSON object: vectors, mismatches, cycles, items_per_cycle, latency_cycles.
#include TB_HDR
#include "verilated.h"

#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <deque>
#include <fstream>
#include <random>
#include <sstream>
#include <string>
#include <type_traits>
#include <vector>

#define TB_CONCAT2(a, b) a##b
#define TB_CONCAT(a, b) TB_CONCAT2(a, b)
#define TB_PORT(channel, suffix) TB_CONCAT(channel, suffix)

namespace {

using Words = std::vector<uint32_t>;  // a bit vector, bit 0 = LSB of word 0

// Tuple fields packed as XLS packs a channel's tuple: element 0 in the most significant bits.
Words pack(const std::vector<int>& widths, const std::vector<uint64_t>& values) {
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

std::vector<uint64_t> unpack(const std::vector<int>& widths, const Words& words) {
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

std::vector<int> read_widths(std::istream& in, const char* label) {
  std::string line, word;
  std::getline(in, line);
  std::istringstream fields(line);
  fields >> word;
  if (word != label) {
    std::fprintf(stderr, "vectors: expected a line starting with '%s'\n", label);
    std::exit(2);
  }
  std::vector<int> widths;
  for (int w; fields >> w;) widths.push_back(w);
  return widths;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 6) {
    std::fprintf(stderr, "usage: %s VECTORS P_VALID P_READY SEED RESET_CYCLE\n", argv[0]);
    return 2;
  }
  std::ifstream file(argv[1]);
  if (!file) {
    std::fprintf(stderr, "%s: cannot open\n", argv[1]);
    return 2;
  }
  const double p_valid = std::atof(argv[2]), p_ready = std::atof(argv[3]);
  std::mt19937_64 rng(std::strtoull(argv[4], nullptr, 10));
  const long reset_cycle = std::atol(argv[5]);
  const std::vector<int> in_widths = read_widths(file, "inputs"), out_widths = read_widths(file, "outputs");
  std::vector<std::vector<uint64_t>> inputs, expected;
  for (std::string line; std::getline(file, line);) {
    std::istringstream words(line);
    std::vector<uint64_t> row;
    for (std::string w; words >> w;) row.push_back(std::strtoull(w.c_str(), nullptr, 16));
    if (row.size() != in_widths.size() + out_widths.size()) {
      std::fprintf(stderr, "%s: a row with %zu words\n", argv[1], row.size());
      return 2;
    }
    inputs.emplace_back(row.begin(), row.begin() + in_widths.size());
    expected.emplace_back(row.begin() + in_widths.size(), row.end());
  }

  auto* top = new TB_TOP;
  std::uniform_real_distribution<double> coin(0.0, 1.0);
  auto tick = [&] {
    top->clk = 1;
    top->eval();
    top->clk = 0;
    top->eval();
  };
  auto reset = [&] {
    top->rst = 1;
    top->TB_PORT(TB_IN, _vld) = 0;
    top->TB_PORT(TB_OUT, _rdy) = 0;
    for (int i = 0; i < 3; ++i) tick();
    top->rst = 0;
    top->eval();
  };
  top->clk = 0;
  reset();

  const std::size_t n = inputs.size();
  std::size_t next = 0, compared = 0, mismatches = 0;
  std::deque<std::size_t> in_flight;
  std::vector<long> accepted(n, 0);
  long latency_min = -1, cycle = 0;
  bool holding = false;
  const long limit = 1000 + static_cast<long>(n) * 200;
  while (compared < n && cycle < limit) {
    if (cycle == reset_cycle) {
      // Items in flight are lost by the reset: send them again.
      if (!in_flight.empty()) next = in_flight.front();
      in_flight.clear();
      holding = false;
      reset();
    }
    if (!holding && next < n && coin(rng) < p_valid) {
      holding = true;
      set_port(top->TB_IN, pack(in_widths, inputs[next]));
    }
    top->TB_PORT(TB_IN, _vld) = holding;
    top->TB_PORT(TB_OUT, _rdy) = coin(rng) < p_ready;
    top->eval();  // ready depends on valid: sample it after driving valid
    const bool in_fire = holding && top->TB_PORT(TB_IN, _rdy);
    const bool out_fire = top->TB_PORT(TB_OUT, _vld) && top->TB_PORT(TB_OUT, _rdy);
    if (out_fire) {
      if (in_flight.empty()) {
        ++mismatches;  // an output nobody asked for
      } else {
        const std::size_t item = in_flight.front();
        in_flight.pop_front();
        if (unpack(out_widths, get_port(top->TB_OUT)) != expected[item]) {
          if (mismatches < 5) std::fprintf(stderr, "mismatch at vector %zu\n", item);
          ++mismatches;
        }
        const long latency = cycle - accepted[item];
        if (latency_min < 0 || latency < latency_min) latency_min = latency;
        ++compared;
      }
    }
    if (in_fire) {
      accepted[next] = cycle;
      in_flight.push_back(next++);
      holding = false;
    }
    tick();
    ++cycle;
  }
  if (compared < n) mismatches += n - compared;  // outputs that never came
  std::printf("{\"vectors\": %zu, \"mismatches\": %zu, \"cycles\": %ld, \"items_per_cycle\": %.4f, \"latency_cycles\": %ld}\n",
              n, mismatches, cycle, cycle ? double(n) / cycle : 0.0, latency_min);
  top->final();
  delete top;
  return mismatches ? 1 : 0;
}
