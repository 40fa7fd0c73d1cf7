// The units as the RTL flow sees them: each unit of the pipeline description
// (hls/pipeline/description.h) recorded with hls::Traced from the very kernel function the
// C-simulation runs, with the constants of one frame (lights, Rd table, scales), and test vectors
// whose expected outputs come from the same kernel functions run with hls::Fixed.
#pragma once

#include "hls/pipeline/description.h"
#include "hls/trace.h"
#include "host/accel/profile.h"
#include "host/scene/frame.h"

#include <nlohmann/json.hpp>

#include <string>
#include <vector>

namespace sss {

struct TracedUnit {
  hls::pipeline::Unit unit;  // its ports, as the description has them
  hls::TraceGraph graph;
  std::vector<std::vector<hls::Fixed>> vectors;  // each: the inputs then the expected outputs, in port order
};

// Records every unit of `description` for `frame` with the profile's formats and makes
// `random_vectors` random test vectors per unit, besides vectors taken from the frame itself and
// every port's extremes. Throws std::logic_error when a kernel's traced output has another format
// than the description gives its port.
std::vector<TracedUnit> trace_units(const hls::pipeline::Description& description, const PreparedFrame& frame,
                                    const Profile& profile, int random_vectors, uint64_t seed);

}  // namespace sss
