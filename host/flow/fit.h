// Fitting the hardware to a scene (`sss fit`): the precision profile and the algorithm sizes a
// scene needs to meet an error bound, derived from what the scene contains - its extent, the
// irradiance its samples receive, its material's Rd, its sample counts, its lights - instead of
// the generic profile's worst case.
#pragma once

#include "hls/pipeline/description.h"
#include "host/scene/frame.h"

#include <nlohmann/json.hpp>

#include <map>
#include <string>
#include <vector>

namespace sss {

// What the derivation reads from a scene, in the kernels' normalised units (host/accel/kernel_pipeline.h).
// "Typical" values are flux-weighted means: the magnitudes that carry the image.
struct SceneBounds {
  int stl_count = 0;            // samples in the STL
  int lit_count = 0;            // samples above the threshold: the ASL's fill
  int lights = 0;
  int visible_pixels = 0;
  double distance2_max = 0.0;   // the largest |x_out - x_in|^2 inside the bounding box
  double length_mm = 1.0;       // millimetres per normalised unit
  double extent_mm = 0.0;       // the bounding box's diagonal: no two points are farther apart
  double area_max = 0.0, area_typical = 0.0;              // sample area / mean area
  double irradiance_typical = 0.0;                        // E / the largest possible E
  double flux_max = 0.0, flux_typical = 0.0, flux_sum = 0.0;  // E * area, the ASL word; flux_sum bounds B
  double intensity_min = 1.0;   // the smallest normalised light intensity (the sampler's constants)
  double channel_scale_min = 1.0, channel_scale_max = 1.0;  // the accumulator's output constants
  double sum_typical = 0.0;     // B per pixel, typical
  double radiance_typical = 0.0, radiance_max = 0.0;       // L_sss (normalised) per pixel, and B * scale
  // Point lights (normalised units), over every STL sample: the largest coordinate or reference
  // distance d_ref of a light, the range of the distance d to it, and of d_ref / d.
  bool point_lights = false;
  double light_position_max = 0.0;
  double point_distance_min = 0.0, point_distance_max = 0.0;
  double distance_ratio_min = 0.0, distance_ratio_max = 0.0;
};

// The bounds of `inputs` with its current algorithm settings; `float_sss` is the float mode's
// subsurface term of the same inputs (for the output-side magnitudes).
SceneBounds scene_bounds(const PreparedFrame& inputs, const std::vector<glm::vec3>& float_sss);

// The Rd table's range for an entry LSB (as a fraction of the largest word): where Rd falls
// below half an LSB in every channel, or the object's extent, whichever is smaller. Logs why.
double fitted_table_range_mm(const Material& material, int entry_frac, double extent_mm, std::vector<std::string>& log);

// The smallest entry fraction bits that resolve the table's energy-carrying words to `error`
// with `guard` spare bits.
int fitted_entry_frac(const Material& material, double range_mm, double error, int guard);

// The fitted profile's JSON (the generic profile's layout, data/profiles/default.json): every
// format from `bounds`, the bound `error` and `guard` spare bits (the retry loop widens them),
// plus `extra_int_bits` for signals that saturated in an earlier attempt. Appends one line per
// decision to `log`.
struct FitSizes {
  int table_size = 1024;
  double table_range_mm = 0.0;
  bool interpolate = false;
  int entry_frac = 18;
  int lanes = 4;
  int asl_depth = 2048;
};
nlohmann::json fitted_profile(const nlohmann::json& generic, const SceneBounds& bounds, const Material& material,
                              const FitSizes& sizes, double error, int guard,
                              const std::map<std::string, int>& extra_int_bits, std::vector<std::string>& log);

// The units' latencies in cycles of the default profile at 4000 ps, as co-simulated by `sss hls`
// (hls_report.json units.*.latency_cycles): the estimate the fit sizes the lanes with before the
// fitted design is synthesised (a unit's latency changes little with its widths).
std::map<std::string, long> nominal_unit_latency();

// The fewest accumulator lanes (up to 4096; -1 if none) whose frame takes at most clock_hz / fps
// cycles in the pipeline's cycle model (hls/pipeline/schedule.h: pass 1, then per group of
// lanes x slots the load, every ASL entry to every slot, the drain and the output).
int lanes_for_frame_rate(const hls::pipeline::Description& description, const SceneBounds& bounds, double fps,
                         double clock_hz, const std::map<std::string, long>& unit_latency);

}  // namespace sss
