// Co-simulation bench for one XLS-generated streaming kernel (a proc with ready/valid channels
// TB_IN and TB_OUT): replays test vectors whose expected outputs come from the C-simulation,
// with random valid gaps on the input, random backpressure on the output and, optionally, a
// reset in the middle of the stream, and compares every output bit for bit.
//
// Built per kernel with -DTB_TOP=V<kernel> -DTB_HDR='"V<kernel>.h"' -DTB_IN=<kernel>_in
// -DTB_OUT=<kernel>_out. Usage: tb VECTORS P_VALID P_READY SEED RESET_CYCLE(-1: none), VECTORS
// the unit's vector set (host/support/vector_set.h) with streams "in" and "out".
// Prints one JSON object: vectors, mismatches, cycles, items_per_cycle, latency_cycles.
#include TB_HDR
#include "verilated.h"
#include "host/support/vector_set.h"
#include "tb_ports.h"

#include <cstdio>
#include <cstdlib>
#include <deque>
#include <fstream>
#include <random>
#include <string>
#include <vector>

#define TB_CONCAT2(a, b) a##b
#define TB_CONCAT(a, b) TB_CONCAT2(a, b)
#define TB_PORT(channel, suffix) TB_CONCAT(channel, suffix)

using namespace tb;

int main(int argc, char** argv) {
  BenchArguments args;
  parse_bench_arguments(argc, argv, 0, "VECTORS P_VALID P_READY SEED RESET_CYCLE", args);
  auto& [path, p_valid, p_ready, rng, reset_cycle] = args;
  std::vector<int> in_widths, out_widths;
  std::vector<std::vector<uint64_t>> inputs, expected;
  try {
    const sss::VectorSet set = sss::VectorSet::read(path);
    const sss::VectorStream in = set.stream("in"), out = set.stream("out");
    if (in.rows.size() != out.rows.size()) throw std::runtime_error(path + ": streams in and out differ in length");
    in_widths = in.widths(), out_widths = out.widths();
    inputs = in.rows, expected = out.rows;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "%s\n", e.what());
    return 2;
  }

  auto* top = new TB_TOP;
  std::uniform_real_distribution<double> coin(0.0, 1.0);
  auto tick = [&] { clock_cycle(*top); };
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
