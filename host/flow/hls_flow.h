// The HLS flow's front end and driver, shared by `sss hls` and `render --mode rtl`: records
// every kernel's datapath from its C++ source (hls::Traced), writes the XLS IR, the test vectors
// and DIR/flow.json, and runs scripts/xls_flow.py (XLS codegen, lint, Yosys, co-simulation, and
// the whole-pipeline top level co-simulated on the frame dumped in DIR/vectors/frame).
#pragma once

#include "host/scene/frame.h"
#include "hls/pipeline/description.h"
#include "host/accel/profile.h"

#include <nlohmann/json.hpp>

#include <string>

namespace sss {

struct HlsFlowSettings {
  int clock_ps = 4000;
  std::string delay_model = "asap7";
  int vectors = 2000;  // random vectors per unit, besides the frame's own
  int lanes = 1;
  // Products wider than this are lowered as partial products that each fit the target's
  // multiplier (18: the LFE5U's MULT18X18D), so that XLS can pipeline them; 0: one smul/umul each.
  int multiplier_width = 18;
  bool ecp5 = true;    // ECP5 synthesis, place and route (fmax)
  bool cosim = true;   // Verilator co-simulation of every unit and of the whole pipeline
  bool route_top = false;  // synthesise, place and route the whole top on the LFE5U-85F (slow)
  int route_seeds = 1;     // placements of the top (nextpnr seeds 1..N); the fastest is kept
  int route_timeout_s = 0; // a seed's place and route stopped after this many seconds; 0: never
  bool rtl_frame = false;  // only the Verilog and the whole pipeline's frame (render --mode rtl)
  std::string trace;       // a unit or "top": its co-simulation dumped as FST waveforms; empty: none
  bool axi_stream = false; // also co-simulate the frame through the AXI4-Stream wrapper
};

// The pipeline description of a scene with a profile: its light count and Rd table size.
hls::pipeline::Description describe_pipeline(const Scene& scene, const Profile& profile);

// Where the whole pipeline's frame goes: a `render --mode fixed` dump of a frame of the same
// scene (the kernels' constants do not depend on the resolution).
std::string hls_frame_vectors_dir(const std::string& out);

// `model` is the frame whose kernels are recorded; `frame_info` describes it for the frame model
// (flow.json "frame"); `top_frame` is the size of the frame dumped in hls_frame_vectors_dir(out).
void run_hls_flow(const std::string& out, const PreparedFrame& model, const Profile& profile, const HlsFlowSettings& settings,
                  const nlohmann::json& frame_info, const nlohmann::json& top_frame);

// render --mode rtl: `fixed` is fixed mode's result for the frame, whose streams were dumped in
// hls_frame_vectors_dir(out). Runs the flow up to the whole pipeline's bench on that frame and
// replaces fixed.radiance by the RTL's L_sss. Returns the bench's result (mismatches against the
// C-simulation, cycles, lanes).
nlohmann::json rtl_subsurface(const PreparedFrame& inputs, const Profile& profile, const std::string& out,
                              SubsurfaceResult& fixed);

}  // namespace sss
