// Co-simulation bench for the whole pipeline (module sss_top, scripts/flow/top.py): plays a
// frame's STL and pixel streams, as dumped by `render --mode fixed --dump-vectors`, into the
// Verilog, with random valid gaps, random backpressure on l_sss_out and optionally a reset in the
// middle of the frame (after which the frame starts again), and compares every L_sss word and
// the ASL count with the C-simulation's, bit for bit.
//
// Usage: top_tb FRAME P_VALID P_READY SEED RESET_CYCLE(-1: none) OUTPUT(- : none)
// FRAME: the frame's vector set (host/support/vector_set.h): streams sampler_in (the STL record
// as stl_in packs it), accumulator_in (pixel_in), accumulator_out (the expected l_sss_out) and
// the note asl_count. OUTPUT receives the RTL's L_sss as a vector set (stream l_sss). Prints one
// JSON object.
#include "Vsss_top.h"
#include "verilated.h"
#include "host/support/vector_set.h"
#include "tb_ports.h"

#include <cstdio>
#include <cstdlib>
#include <random>
#include <string>
#include <vector>

using namespace tb;

int main(int argc, char** argv) {
  BenchArguments args;
  parse_bench_arguments(argc, argv, 1, "FRAME P_VALID P_READY SEED RESET_CYCLE OUTPUT", args);
  auto& [frame_dir, p_valid, p_ready, rng, reset_cycle] = args;
  const std::string output_path = argv[6];
  sss::VectorStream stl, pixels, expected;
  long asl_expected = -1;
  try {
    const sss::VectorSet frame = sss::VectorSet::read(frame_dir);
    stl = frame.stream("sampler_in"), pixels = frame.stream("accumulator_in"), expected = frame.stream("accumulator_out");
    asl_expected = frame.manifest["notes"]["asl_count"].get<long>();
    if (pixels.rows.size() != expected.rows.size()) throw std::runtime_error(frame_dir + ": pixel and L_sss streams differ in length");
  } catch (const std::exception& e) {
    std::fprintf(stderr, "%s\n", e.what());
    return 2;
  }
  const long stl_count = static_cast<long>(stl.rows.size()), pixel_count = static_cast<long>(pixels.rows.size());
  const std::vector<int> stl_widths = stl.widths(), pixel_widths = pixels.widths();

  auto* top = new Vsss_top;
  std::uniform_real_distribution<double> coin(0.0, 1.0);
  auto tick = [&] { clock_cycle(*top); };
  std::size_t next_stl = 0, next_pixel = 0;
  bool holding_stl = false, holding_pixel = false;
  std::vector<std::vector<uint64_t>> received;
  auto reset = [&] {  // the frame starts again
    top->rst = 1;
    top->stl_in_vld = 0;
    top->pixel_in_vld = 0;
    top->l_sss_out_rdy = 0;
    for (int i = 0; i < 3; ++i) tick();
    top->rst = 0;
    top->eval();
    next_stl = next_pixel = 0;
    holding_stl = holding_pixel = false;
    received.clear();
  };
  top->clk = 0;
  top->stl_count = static_cast<uint32_t>(stl_count);
  top->pixel_count = static_cast<uint32_t>(pixel_count);
  reset();

  long cycle = 0, frame_start = 0, first_output = -1;
  // Generous: every pixel against every ASL entry at one lane, slowed by the gaps.
  const long limit = 1000 + 8 * (stl_count + pixel_count) + 4 * (pixel_count + 64) * (asl_expected + 64);
  while (!(top->done && static_cast<long>(received.size()) == pixel_count) && cycle < limit) {
    if (cycle == reset_cycle) {
      reset();
      frame_start = cycle;
      first_output = -1;
    }
    if (!holding_stl && next_stl < stl.rows.size() && coin(rng) < p_valid) {
      holding_stl = true;
      set_port(top->stl_in, pack(stl_widths, stl.rows[next_stl]));
    }
    if (!holding_pixel && next_pixel < pixels.rows.size() && coin(rng) < p_valid) {
      holding_pixel = true;
      set_port(top->pixel_in, pack(pixel_widths, pixels.rows[next_pixel]));
    }
    top->stl_in_vld = holding_stl;
    top->pixel_in_vld = holding_pixel;
    top->l_sss_out_rdy = coin(rng) < p_ready;
    top->eval();
    if (holding_stl && top->stl_in_rdy) ++next_stl, holding_stl = false;
    if (holding_pixel && top->pixel_in_rdy) ++next_pixel, holding_pixel = false;
    if (top->l_sss_out_vld && top->l_sss_out_rdy) {
      if (first_output < 0) first_output = cycle - frame_start;
      received.push_back(unpack(expected.widths(), get_port(top->l_sss_out)));
    }
    tick();
    ++cycle;
  }
  std::size_t mismatches = 0;
  for (long p = 0; p < pixel_count; ++p) {
    const bool same = p < static_cast<long>(received.size()) && received[p] == expected.rows[p];
    if (!same && mismatches < 5) std::fprintf(stderr, "top: pixel %ld differs from the C-simulation\n", p);
    mismatches += !same;
  }
  const long asl_count = static_cast<long>(top->asl_count);
  if (asl_count != asl_expected) {
    std::fprintf(stderr, "top: ASL count %ld, the C-simulation's %ld\n", asl_count, asl_expected);
    ++mismatches;
  }
  if (output_path != "-") {
    sss::VectorSetWriter out(output_path);
    out.write_stream("l_sss", {expected.fields, received});
    out.finish();
  }
  const long frame_cycles = cycle - frame_start;
  std::printf("{\"pixels\": %ld, \"vectors\": %ld, \"mismatches\": %zu, \"cycles\": %ld, \"items_per_cycle\": %.6f, "
              "\"pairs_per_cycle\": %.4f, \"latency_cycles\": %ld, \"asl_count\": %ld, \"asl_overflow\": %u, "
              "\"finished\": %s}\n",
              pixel_count, stl_count + pixel_count, mismatches, frame_cycles,
              frame_cycles ? double(pixel_count) / frame_cycles : 0.0,
              frame_cycles ? double(pixel_count) * asl_count / frame_cycles : 0.0, first_output, asl_count,
              static_cast<unsigned>(top->asl_overflow), top->done ? "true" : "false");
  top->final();
  delete top;
  return mismatches ? 1 : 0;
}
