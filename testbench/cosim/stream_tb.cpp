// Co-simulation bench for one XLS-generated streaming kernel (ready/valid stream ports TB_IN and
// TB_OUT: scripts/flow/xls_units.py stream_wrapper): replays test vectors whose expected outputs
// come from the C-simulation, with random valid gaps on the input, random backpressure on the
// output (P_READY; the flow's units cannot stall, so it runs them with 1) and, optionally, a
// reset in the middle of the stream, and compares every output bit for bit.
//
// Built per kernel with -DTB_TOP=V<kernel> -DTB_HDR='"V<kernel>.h"' -DTB_IN=<kernel>_in
// -DTB_OUT=<kernel>_out (and -DTB_TRACE with --trace-fst for a waveform). Usage: tb VECTORS
// P_VALID P_READY SEED RESET_CYCLE(-1: none) [--fst FILE FIRST LAST], VECTORS the unit's vector
// set (host/support/vector_set.h) with streams "in" and "out".
// Prints one JSON object: vectors, mismatches, cycles, items_per_cycle, latency_cycles and
// first_mismatch (field by field: name, format, expected and received; null without one).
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
  const std::string& path = args.vectors;
  const double p_valid = args.p_valid, p_ready = args.p_ready;
  const long reset_cycle = args.reset_cycle;
  std::mt19937_64& rng = args.rng;
  std::vector<int> in_widths, out_widths;
  std::vector<sss::VectorField> out_fields;
  std::vector<std::vector<uint64_t>> inputs, expected;
  try {
    const sss::VectorSet set = sss::VectorSet::read(path);
    const sss::VectorStream in = set.stream("in"), out = set.stream("out");
    if (in.rows.size() != out.rows.size()) throw std::runtime_error(path + ": streams in and out differ in length");
    in_widths = in.widths(), out_widths = out.widths(), out_fields = out.fields;
    inputs = in.rows, expected = out.rows;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "%s\n", e.what());
    return 2;
  }

  auto* top = new TB_TOP;
  Clock<TB_TOP> clock(*top, top->clk);
  if (!args.fst.empty()) clock.open_waveform(args.fst, args.fst_first, args.fst_last);
  std::uniform_real_distribution<double> coin(0.0, 1.0);
  auto reset = [&] {
    top->rst = 1;
    top->TB_PORT(TB_IN, _vld) = 0;
    top->TB_PORT(TB_OUT, _rdy) = 0;
    for (int i = 0; i < 3; ++i) clock.settle(), clock.tick();
    top->rst = 0;
  };
  top->clk = 0;
  clock.at_cycle(0);
  reset();

  const std::size_t n = inputs.size();
  std::size_t next = 0, compared = 0, mismatches = 0;
  std::deque<std::size_t> in_flight;
  std::vector<long> accepted(n, 0);
  long latency_min = -1, cycle = 0;
  bool holding = false;
  Mismatch first;
  const long limit = 1000 + static_cast<long>(n) * 200;
  while (compared < n && cycle < limit) {
    clock.at_cycle(cycle);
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
    clock.settle();  // ready depends on valid: sample it after driving valid
    const bool in_fire = holding && top->TB_PORT(TB_IN, _rdy);
    const bool out_fire = top->TB_PORT(TB_OUT, _vld) && top->TB_PORT(TB_OUT, _rdy);
    if (out_fire) {
      if (in_flight.empty()) {
        missing_record("an output nobody asked for", -1, cycle, clock.time(), mismatches, first);
        ++mismatches;
      } else {
        const std::size_t item = in_flight.front();
        in_flight.pop_front();
        if (!same_record(out_fields, expected[item], unpack(out_widths, get_port(top->TB_OUT)), "vector", static_cast<long>(item),
                         cycle, clock.time(), mismatches, first))
          ++mismatches;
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
    clock.tick();
    ++cycle;
  }
  if (compared < n) {  // outputs that never came
    missing_record(std::to_string(n - compared) + " outputs never came", static_cast<long>(compared), cycle, clock.time(),
                   mismatches, first);
    mismatches += n - compared;
  }
  const nlohmann::json result = {{"vectors", n}, {"mismatches", mismatches}, {"cycles", cycle},
                                 {"items_per_cycle", cycle ? std::round(1e4 * double(n) / cycle) / 1e4 : 0.0},
                                 {"latency_cycles", latency_min},
                                 {"first_mismatch", mismatches ? first.to_json() : nlohmann::json()}};
  std::printf("%s\n", result.dump().c_str());
  clock.close();
  top->final();
  delete top;
  return mismatches ? 1 : 0;
}
