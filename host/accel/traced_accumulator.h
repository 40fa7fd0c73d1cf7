// Fixed mode's pass 2, fast: the accumulator kernel's own per-cycle step (hls::accumulate with
// the frame's Rd ROM as constants) recorded with hls::Traced and compiled into a TraceProgram,
// run over a batch of pixels against each ASL entry in turn, the entry broadcast to every lane
// as in the hardware. Every pixel still sums the entries in ASL order, so the results and the
// saturation counts are hls::accumulator<hls::Fixed>'s, bit for bit (the tests hold it to
// that), at a fraction of its time: hls::Fixed recomputes formats at every operation, the
// program resolves them once per node.
#pragma once

#include "hls/kernels/accumulator.h"
#include "hls/kernels/rd_rom.h"
#include "hls/trace_program.h"

#include <array>
#include <cstddef>
#include <vector>

namespace sss {

class TracedAccumulator {
 public:
  // The pixels processed together: a node's dispatch is paid once for all of them, and the
  // values of every node over the batch (under 100 kB) stay in the L2 cache. Measured faster
  // than 64 or 128 (pass 2 hands out chunks of 256 pixels too).
  static constexpr int kBatch = 256;

  // `entry_position` and `flux`: the formats of the ASL entries' fields.
  TracedAccumulator(const hls::RdRom<hls::Fixed>& rom, const hls::AccumulatorConfig<hls::Fixed>& config,
                    const hls::Format& entry_position, const hls::Format& flux);

  // What hls::accumulator(pixels, out, count, asl, rom, config) computes.
  void run(hls::Stream<hls::PixelRecord<hls::Fixed>>& pixels, hls::Stream<hls::Rgb<hls::Fixed>>& out, std::size_t count,
           const std::vector<hls::AslEntry<hls::Fixed>>& asl) const;

  const hls::TraceProgram& program() const { return program_; }

 private:
  hls::AccumulatorConfig<hls::Fixed> config_;
  hls::TraceProgram program_;
  // Input indices of the program.
  std::array<int, 3> sum_, position_, entry_position_, flux_;
};

}  // namespace sss
