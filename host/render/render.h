// One frame in one mode: the subsurface term from that mode, the surface terms, the
// composition (paper Fig. 5), and the files and report it writes.
#pragma once

#include "host/support/files.h"
#include "host/scene/frame.h"
#include "host/support/image_io.h"
#include "host/accel/profile.h"

#include <nlohmann/json.hpp>

#include <array>
#include <string>

namespace sss {

// FloatAnalytic: float mode with Rd evaluated directly, not read from the table (the paper's
// Table 1 row "without Rd table"), to measure what the table buys. Fixed: the bit-accurate
// kernels (hls::Fixed) with the widths of a precision profile.
// Rtl: fixed mode's frame through the whole pipeline's Verilog (sss_top under Verilator).
enum class Mode { Reference, Float, FloatAnalytic, Fixed, Rtl };

// "reference", "float" or "float-analytic"; a mode this build does not have is an error that says so.
Mode parse_mode(const std::string& name);
std::string mode_name(Mode mode);

struct RenderedFrame {
  Mode mode = Mode::Float;
  Image beauty, subsurface, surface;
  Image subsurface_error;  // reference mode: the estimated error bound of `subsurface`
  SubsurfaceResult sss;
  nlohmann::json rtl;  // rtl mode: the whole-pipeline co-simulation of the frame
  nlohmann::json sample_spacing;  // the kernel modes: sample_spacing_report of the frame
  nlohmann::json output_points;   // the kernel modes: {stride, evaluated, visible} (host/render/output_points.h)
  std::array<double, 3> near_field_reflectance{};  // R_near per channel, when the pixels give the near field
  double shade_ms = 0.0, total_ms = 0.0;
};

// `profile` is needed by (and only used in) fixed and rtl modes; its saturation counters are
// reset first. `golden_vectors_dir`, in fixed mode: where to dump every kernel's streams (empty:
// no dump); in rtl mode: the HLS flow's folder (required).
RenderedFrame render_frame(const PreparedFrame& inputs, Mode mode, Profile* profile = nullptr,
                   const std::string& golden_vectors_dir = "");

// The STL's mean spacing against the one the material needs for point samples
// (host/physics/dipole.h needed_sample_spacing_mm): {mean_mm, needed_mm, samples_needed, reached}.
nlohmann::json sample_spacing_report(const PreparedFrame& inputs, const SubsurfaceResult& sss);

// Refuses a scene that needs more than the profile's hardware has (capacities, lights).
void check_scene_fits(const Scene& scene, const Profile& profile);

// beauty.png, beauty.exr, sss.exr (the subsurface term alone, linear), sss.png, surface.png; in
// reference mode also sss_error.exr (the estimated error bound of sss.exr). Returns their names.
std::vector<std::string> write_frame_images(const RenderedFrame& frame, const std::string& dir, float exposure);

// The report fields of README.md "report.json".
nlohmann::json frame_report(const PreparedFrame& inputs, const RenderedFrame& frame, const Profile* profile = nullptr);

}  // namespace sss
