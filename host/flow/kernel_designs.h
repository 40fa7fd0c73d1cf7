// The kernels as the RTL flow sees them: each kernel's per-element datapath recorded with
// hls::Traced (the very kernel source the C-simulation runs), with the constants of one frame
// (lights, Rd table, scales), and test vectors whose expected outputs come from the same
// kernel functions run with hls::Fixed.
#pragma once

#include "hls/trace.h"
#include "host/scene/frame.h"
#include "host/accel/profile.h"

#include <nlohmann/json.hpp>

#include <string>
#include <vector>

namespace sss {

struct KernelDesign {
  std::string name;         // sampler, compactor, rd_rom, accumulator, accumulator_output
  std::string description;  // what one call computes
  hls::TraceGraph graph;
  std::vector<std::vector<hls::Fixed>> vectors; // each: the inputs then the expected outputs

  // {"inputs": [{name, width, frac, signed}], "outputs": [...], "vectors": [[unsigned words]]}
  nlohmann::json vectors_json() const;
};

// What pass 1 of the fixed-point pipeline leaves for pass 2: the frame's work, for the
// frame-time model.
struct FrameWork {
  int stl_count = 0;
  int asl_count = 0;
  int visible_pixels = 0;
};
FrameWork fixed_point_frame_work(const FrameInputs& frame, const Profile& profile);

// Records every kernel for `frame` with the profile's formats and makes `random_vectors` random
// test vectors per kernel, besides vectors taken from the frame itself.
std::vector<KernelDesign> trace_kernels(const FrameInputs& frame, const Profile& profile, int random_vectors,
                                        uint64_t seed);

}  // namespace sss
