// Compactor kernel (pass 1, paper 2.2): writes to the Adaptive Sampling List only the samples
// whose irradiance exceeds the threshold (in any channel), as (x_in, E * area). Survivors beyond
// the ASL capacity are dropped in stream order (the first `capacity` survive) and counted, so an
// overflow is always reported, never silent.
#pragma once

#include "hls/kernels/formats.h"
#include "hls/kernels/records.h"
#include "hls/stream.h"

#include <cstddef>
#include <vector>

namespace hls {

struct CompactorCounts {
  std::size_t kept = 0;             // ASL entries written
  std::size_t below_threshold = 0;  // samples dropped because E <= threshold
  std::size_t overflow = 0;         // samples above threshold dropped for lack of capacity
};

// The per-sample datapath: is the sample kept (before the capacity check), and its ASL word.
template <class Num>
auto above_threshold(const IrradianceSample<Num>& sample, const Num& threshold) {
  return max_channel(sample.irradiance) > threshold;
}
template <class Num>
AslEntry<Num> asl_entry(const IrradianceSample<Num>& sample, const CompactorFormats& formats) {
  Rgb<Num> flux;
  for (int c = 0; c < 3; ++c) flux[c] = quantize(sample.irradiance[c] * sample.area, formats.flux);
  return {sample.position, flux};
}

template <class Num>
CompactorCounts compactor(Stream<IrradianceSample<Num>>& in, std::size_t count, const Num& threshold,
                          std::vector<AslEntry<Num>>& asl, std::size_t capacity, const CompactorFormats& formats) {
  CompactorCounts counts;
  asl.clear();
  for (std::size_t i = 0; i < count; ++i) {
    const IrradianceSample<Num> sample = in.read();
    const bool above = above_threshold(sample, threshold);
    const bool room = counts.kept < capacity;
    counts.below_threshold += !above;
    counts.overflow += above && !room;
    if (above && room) {  // the RAM's write enable
      asl.push_back(asl_entry(sample, formats));
      ++counts.kept;
    }
  }
  return counts;
}

}  // namespace hls
