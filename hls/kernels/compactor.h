// Compactor kernel (pass 1, paper 2.2): writes to the Adaptive Sampling List only the samples
// whose irradiance exceeds the threshold (in any channel), as (x_in, E * area). Survivors beyond
// the ASL capacity are dropped in stream order (the first `capacity` survive) and counted, so an
// overflow is always reported, never silent.
#pragma once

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

template <class Num>
CompactorCounts compactor(Stream<IrradianceSample<Num>>& in, std::size_t count, Num threshold,
                          std::vector<AslEntry<Num>>& asl, std::size_t capacity) {
  CompactorCounts counts;
  asl.clear();
  for (std::size_t i = 0; i < count; ++i) {
    const IrradianceSample<Num> sample = in.read();
    if (!(max_channel(sample.irradiance) > threshold)) {
      ++counts.below_threshold;
    } else if (counts.kept >= capacity) {
      ++counts.overflow;
    } else {
      asl.push_back({sample.position, scale(sample.irradiance, sample.area_mm2)});
      ++counts.kept;
    }
  }
  return counts;
}

}  // namespace hls
