// Co-simulation bench for the whole pipeline (module sss_top, scripts/flow/top.py): plays a
// frame's STL and pixel streams, as dumped by `render --mode fixed --dump-vectors`, into the
// Verilog, with random valid gaps, random backpressure on l_sss_out and optionally a reset in the
// middle of the frame (after which the frame starts again), and compares every L_sss word and
// the ASL count with the C-simulation's, bit for bit.
//
// Usage: top_tb FRAME P_VALID P_READY SEED RESET_CYCLE(-1: none) OUTPUT(- : none)
//        [--fst FILE FIRST LAST] (a waveform of those cycles; built with -DTB_TRACE, --trace-fst)
// FRAME: the frame's vector set (host/support/vector_set.h): streams sampler_in (the STL record
// as stl_in packs it), accumulator_in (pixel_in), accumulator_out (the expected l_sss_out) and
// the note asl_count. OUTPUT receives the RTL's L_sss as a vector set (stream l_sss). Prints one
// JSON object, with the first mismatching pixel field by field.
//
// Built with -DTB_AXI_STREAM, the same bench drives the AXI4-Stream wrapper sss_top_axis
// (scripts/flow/axi_stream.py) instead: tdata/tvalid/tready for the streams, an active-low
// reset, tlast driven on the last STL record and the last pixel and checked on the last L_sss;
// a wrong tlast or a raised framing_error counts as a mismatch.
#ifdef TB_AXI_STREAM
#include "Vsss_top_axis.h"
using Model = Vsss_top_axis;
#define TB_CLK aclk
#define TB_RESET(model, on) ((model).aresetn = !(on))
#define TB_STL_IN s_axis_stl_tdata
#define TB_STL_VALID s_axis_stl_tvalid
#define TB_STL_READY s_axis_stl_tready
#define TB_PIXEL_IN s_axis_pixel_tdata
#define TB_PIXEL_VALID s_axis_pixel_tvalid
#define TB_PIXEL_READY s_axis_pixel_tready
#define TB_L_SSS_OUT m_axis_l_sss_tdata
#define TB_L_SSS_VALID m_axis_l_sss_tvalid
#define TB_L_SSS_READY m_axis_l_sss_tready
#else
#include "Vsss_top.h"
using Model = Vsss_top;
#define TB_CLK clk
#define TB_RESET(model, on) ((model).rst = (on))
#define TB_STL_IN stl_in
#define TB_STL_VALID stl_in_vld
#define TB_STL_READY stl_in_rdy
#define TB_PIXEL_IN pixel_in
#define TB_PIXEL_VALID pixel_in_vld
#define TB_PIXEL_READY pixel_in_rdy
#define TB_L_SSS_OUT l_sss_out
#define TB_L_SSS_VALID l_sss_out_vld
#define TB_L_SSS_READY l_sss_out_rdy
#endif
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
  const std::string& frame_dir = args.vectors;
  const double p_valid = args.p_valid, p_ready = args.p_ready;
  const long reset_cycle = args.reset_cycle;
  std::mt19937_64& rng = args.rng;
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

  auto* top = new Model;
  Clock<Model> clock(*top, top->TB_CLK);
  if (!args.fst.empty()) clock.open_waveform(args.fst, args.fst_first, args.fst_last);
  std::uniform_real_distribution<double> coin(0.0, 1.0);
  std::size_t next_stl = 0, next_pixel = 0;
  bool holding_stl = false, holding_pixel = false;
  std::vector<std::vector<uint64_t>> received;
  std::vector<long> received_cycle, received_time;  // when each L_sss came, for the mismatch report
  std::size_t tlast_errors = 0;
  auto reset = [&] {  // the frame starts again
    TB_RESET(*top, true);
    top->TB_STL_VALID = 0;
    top->TB_PIXEL_VALID = 0;
    top->TB_L_SSS_READY = 0;
    for (int i = 0; i < 3; ++i) clock.settle(), clock.tick();
    TB_RESET(*top, false);
    next_stl = next_pixel = 0;
    holding_stl = holding_pixel = false;
    received.clear(), received_cycle.clear(), received_time.clear();
    tlast_errors = 0;
  };
  top->TB_CLK = 0;
  top->stl_count = static_cast<uint32_t>(stl_count);
  top->pixel_count = static_cast<uint32_t>(pixel_count);
  clock.at_cycle(0);
  reset();

  long cycle = 0, frame_start = 0, first_output = -1;
  // Generous: every pixel against every ASL entry at one lane, slowed by the gaps.
  const long limit = 1000 + 8 * (stl_count + pixel_count) + 4 * (pixel_count + 64) * (asl_expected + 64);
  while (!(top->done && static_cast<long>(received.size()) == pixel_count) && cycle < limit) {
    clock.at_cycle(cycle);
    if (cycle == reset_cycle) {
      reset();
      frame_start = cycle;
      first_output = -1;
    }
    if (!holding_stl && next_stl < stl.rows.size() && coin(rng) < p_valid) {
      holding_stl = true;
      set_port(top->TB_STL_IN, pack(stl_widths, stl.rows[next_stl]));
#ifdef TB_AXI_STREAM
      top->s_axis_stl_tlast = next_stl + 1 == stl.rows.size();
#endif
    }
    if (!holding_pixel && next_pixel < pixels.rows.size() && coin(rng) < p_valid) {
      holding_pixel = true;
      set_port(top->TB_PIXEL_IN, pack(pixel_widths, pixels.rows[next_pixel]));
#ifdef TB_AXI_STREAM
      top->s_axis_pixel_tlast = next_pixel + 1 == pixels.rows.size();
#endif
    }
    top->TB_STL_VALID = holding_stl;
    top->TB_PIXEL_VALID = holding_pixel;
    top->TB_L_SSS_READY = coin(rng) < p_ready;
    clock.settle();
    if (holding_stl && top->TB_STL_READY) ++next_stl, holding_stl = false;
    if (holding_pixel && top->TB_PIXEL_READY) ++next_pixel, holding_pixel = false;
    if (top->TB_L_SSS_VALID && top->TB_L_SSS_READY) {
      if (first_output < 0) first_output = cycle - frame_start;
#ifdef TB_AXI_STREAM
      // tlast marks the frame's last L_sss, and only that one.
      if (top->m_axis_l_sss_tlast != (static_cast<long>(received.size()) + 1 == pixel_count)) {
        if (tlast_errors < 5) std::fprintf(stderr, "top: m_axis_l_sss_tlast is %d on pixel %zu\n", top->m_axis_l_sss_tlast, received.size());
        ++tlast_errors;
      }
#endif
      received.push_back(unpack(expected.widths(), get_port(top->TB_L_SSS_OUT)));
      received_cycle.push_back(cycle), received_time.push_back(clock.time());
    }
    clock.tick();
    ++cycle;
  }
  std::size_t mismatches = 0;
  Mismatch first;
  for (long p = 0; p < pixel_count; ++p) {
    if (p >= static_cast<long>(received.size())) {
      missing_record(std::to_string(pixel_count - p) + " L_sss words never came", p, cycle, clock.time(), mismatches, first);
      mismatches += pixel_count - p;
      break;
    }
    mismatches += !same_record(expected.fields, expected.rows[p], received[p], "pixel", p, received_cycle[p], received_time[p],
                               mismatches, first);
  }
  const long asl_count = static_cast<long>(top->asl_count);
  if (asl_count != asl_expected) {
    std::fprintf(stderr, "top: ASL count %ld, the C-simulation's %ld\n", asl_count, asl_expected);
    missing_record("ASL count " + std::to_string(asl_count) + ", the C-simulation's " + std::to_string(asl_expected), -1, cycle,
                   clock.time(), mismatches, first);
    ++mismatches;
  }
#ifdef TB_AXI_STREAM
  const bool framing_error = top->framing_error;
  if (framing_error) std::fprintf(stderr, "top: framing_error raised: an input tlast disagreed with the counts\n");
  mismatches += tlast_errors + framing_error;
#endif
  if (output_path != "-") {
    sss::VectorSetWriter out(output_path);
    out.write_stream("l_sss", {expected.fields, received});
    out.finish();
  }
  const long frame_cycles = cycle - frame_start;
  const auto rounded = [](double x, double scale) { return std::round(x * scale) / scale; };
  nlohmann::json result = {
      {"pixels", pixel_count}, {"vectors", stl_count + pixel_count}, {"mismatches", mismatches}, {"cycles", frame_cycles},
      {"items_per_cycle", frame_cycles ? rounded(double(pixel_count) / frame_cycles, 1e6) : 0.0},
      {"pairs_per_cycle", frame_cycles ? rounded(double(pixel_count) * asl_count / frame_cycles, 1e4) : 0.0},
      {"latency_cycles", first_output}, {"asl_count", asl_count}, {"asl_overflow", static_cast<unsigned>(top->asl_overflow)},
      {"finished", static_cast<bool>(top->done)}, {"first_mismatch", first.cycle >= 0 ? first.to_json() : nlohmann::json()}};
#ifdef TB_AXI_STREAM
  result["tlast_errors"] = tlast_errors;
  result["framing_error"] = framing_error;
#endif
  std::printf("%s\n", result.dump().c_str());
  clock.close();
  top->final();
  delete top;
  return mismatches ? 1 : 0;
}
