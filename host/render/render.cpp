#include "host/render/render.h"
#include "host/support/errors.h"
#include "host/support/provenance.h"

#include "host/flow/hls_flow.h"
#include "host/accel/kernel_pipeline.h"
#include "host/physics/near_field.h"
#include "host/physics/reference.h"
#include "host/physics/shading.h"
#include "host/render/output_points.h"

#include <unistd.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <stdexcept>

namespace sss {

Mode parse_mode(const std::string& name) {
  if (name == "reference") return Mode::Reference;
  if (name == "float") return Mode::Float;
  if (name == "float-analytic") return Mode::FloatAnalytic;
  if (name == "fixed") return Mode::Fixed;
  if (name == "rtl") return Mode::Rtl;
  throw InputError("unknown mode '" + name + "' (available: reference, float, float-analytic, fixed, rtl)");
}

std::string mode_name(Mode mode) {
  switch (mode) {
    case Mode::Reference: return "reference";
    case Mode::Float: return "float";
    case Mode::FloatAnalytic: return "float-analytic";
    case Mode::Fixed: return "fixed";
    case Mode::Rtl: return "rtl";
  }
  return "?";
}

void check_scene_fits(const Scene& scene, const Profile& profile) {
  const AlgorithmParams& a = scene.algorithm;
  auto refuse = [&](const std::string& what, long long asked, long long has) {
    throw InputError("scene '" + scene.name + "' needs " + what + " of " + std::to_string(asked) +
                             " but profile '" + profile.name + "' has " + std::to_string(has));
  };
  if (a.stl_capacity > profile.stl_depth) refuse("an STL", a.stl_capacity, profile.stl_depth);
  if (a.asl_capacity > profile.asl_depth) refuse("an ASL", a.asl_capacity, profile.asl_depth);
  if (a.table_size > profile.table_depth) refuse("an Rd table", a.table_size, profile.table_depth);
  if (static_cast<int>(scene.lights.size()) > profile.max_lights)
    refuse("a light count", static_cast<long long>(scene.lights.size()), profile.max_lights);
}

nlohmann::json sample_spacing_report(const PreparedFrame& inputs, const SubsurfaceResult& sss) {
  const double needed = needed_sample_spacing_mm(inputs.scene.material, kFootprintRipple);
  const double area_mm2 = surface_area(inputs.mesh) * inputs.scene.mm_per_unit * inputs.scene.mm_per_unit;
  const double samples_needed = std::ceil(area_mm2 / (needed * needed));
  return {{"mean_mm", sss.mean_sample_spacing_mm}, {"needed_mm", needed}, {"samples_needed", samples_needed},
          {"reached", sss.mean_sample_spacing_mm <= needed}};
}

RenderedFrame render_frame(const PreparedFrame& inputs, Mode mode, Profile* profile, const std::string& golden_vectors_dir) {
  using clock = std::chrono::steady_clock;
  const auto start = clock::now();
  RenderedFrame frame;
  frame.mode = mode;
  PipelineSetup setup;
  // The kernel modes evaluate pass 2 at the output points only; at stride 1 those are every
  // visible pixel, and nothing is chosen, copied or interpolated.
  const bool sparse = mode != Mode::Reference && inputs.scene.algorithm.output_stride > 1;
  const OutputPoints points = sparse ? choose_output_points(inputs) : OutputPoints{};
  std::vector<PixelHit> evaluated;
  for (std::size_t p : points.evaluated) evaluated.push_back(inputs.pixels[p]);
  if (sparse) setup.output_points = &evaluated;
  switch (mode) {
    case Mode::Reference: frame.sss = reference_subsurface(inputs); break;
    case Mode::Float: frame.sss = kernel_subsurface<float>(inputs, setup); break;
    case Mode::FloatAnalytic:
      setup.rd_evaluation = RdEvaluation::Analytic;
      frame.sss = kernel_subsurface<float>(inputs, setup);
      break;
    case Mode::Fixed:
    case Mode::Rtl:
      if (!profile) throw std::logic_error("fixed and rtl modes need a precision profile");
      check_scene_fits(inputs.scene, *profile);
      profile->reset_counters();
      setup.formats = profile->formats;
      setup.lanes = profile->lanes;
      if (mode == Mode::Fixed) {
        setup.golden_vectors_dir = golden_vectors_dir;
        frame.sss = kernel_subsurface<hls::Fixed>(inputs, setup);
      } else {
        if (golden_vectors_dir.empty()) throw std::logic_error("rtl mode needs a folder for the HLS flow");
        setup.golden_vectors_dir = hls_frame_vectors_dir(golden_vectors_dir);
        frame.sss = kernel_subsurface<hls::Fixed>(inputs, setup);
        frame.rtl = rtl_subsurface(inputs, *profile, golden_vectors_dir, frame.sss);
      }
      break;
  }

  if (mode != Mode::Reference) {
    frame.output_points = {{"stride", points.stride},
                           {"evaluated", sparse ? points.evaluated.size() : inputs.pixels.size()},
                           {"visible", inputs.pixels.size()}};
    if (sparse) frame.sss.radiance = interpolate_output(points, frame.sss.radiance);
    frame.sample_spacing = sample_spacing_report(inputs, frame.sss);
    const nlohmann::json& spacing = frame.sample_spacing;
    if (!spacing["reached"].get<bool>())
      std::fprintf(stderr,
                   "warning: the STL's %d samples are %.3g mm apart; %s needs %.3g mm for point samples (about %.0f "
                   "samples)%s\n",
                   frame.sss.stl_count, frame.sss.mean_sample_spacing_mm, inputs.scene.material.name.c_str(),
                   spacing["needed_mm"].get<double>(), spacing["samples_needed"].get<double>(),
                   frame.sss.footprint_sigma_mm > 0.0 ? "; the Gaussian footprint stands in, blurring the SSS term"
                                                       : "; expect a dot per sample");
  }
  const auto shade_start = clock::now();
  const PixelShading shading = shade_pixels(inputs.pixels, inputs.scene, *inputs.rays);
  const std::vector<glm::vec3>& surface = shading.surface;
  if (frame.sss.near_field_radius_mm > 0.0) {
    // The near field of Rd, which the table leaves out, from the pixels' own irradiance (at full
    // resolution, also where pass 2 evaluated only the output points).
    const std::array<DipoleChannel, 3> channels = dipole_channels(inputs.scene.material);
    for (int c = 0; c < 3; ++c) frame.near_field_reflectance[c] = near_field_reflectance(channels[c], frame.sss.near_field_radius_mm);
    const std::vector<glm::vec3> near =
        near_field_radiance(inputs.pixels, shading.transmitted_irradiance, inputs.scene, frame.sss.near_field_radius_mm,
                            frame.near_field_reflectance);
    for (std::size_t p = 0; p < near.size(); ++p) frame.sss.radiance[p] += near[p];
  }
  const Camera& camera = inputs.scene.camera;
  frame.beauty = Image(camera.width, camera.height, inputs.scene.background);
  frame.subsurface = Image(camera.width, camera.height);
  frame.surface = Image(camera.width, camera.height, inputs.scene.background);
  for (std::size_t p = 0; p < inputs.pixels.size(); ++p) {
    const uint32_t pixel = inputs.pixels[p].pixel;
    frame.subsurface.pixels[pixel] = frame.sss.radiance[p];
    frame.surface.pixels[pixel] = surface[p];
    frame.beauty.pixels[pixel] = surface[p] + frame.sss.radiance[p];  // Fig. 5: surface + subsurface
  }
  if (!frame.sss.radiance_error.empty()) {
    frame.subsurface_error = Image(camera.width, camera.height);
    for (std::size_t p = 0; p < inputs.pixels.size(); ++p)
      frame.subsurface_error.pixels[inputs.pixels[p].pixel] = frame.sss.radiance_error[p];
  }
  frame.shade_ms = std::chrono::duration<double, std::milli>(clock::now() - shade_start).count();
  frame.total_ms = std::chrono::duration<double, std::milli>(clock::now() - start).count();
  return frame;
}

std::vector<std::string> write_frame_images(const RenderedFrame& frame, const std::string& dir, float exposure) {
  std::filesystem::create_directories(dir);
  write_png(frame.beauty, dir + "/beauty.png", exposure);
  write_exr(frame.beauty, dir + "/beauty.exr");
  write_exr(frame.subsurface, dir + "/sss.exr");
  write_png(frame.subsurface, dir + "/sss.png", exposure);
  write_png(frame.surface, dir + "/surface.png", exposure);
  std::vector<std::string> names = {"beauty.png", "beauty.exr", "sss.exr", "sss.png", "surface.png"};
  if (!frame.sss.radiance_error.empty()) {
    write_exr(frame.subsurface_error, dir + "/sss_error.exr");
    names.push_back("sss_error.exr");
  }
  return names;
}

nlohmann::json frame_report(const PreparedFrame& inputs, const RenderedFrame& frame, const Profile* profile) {
  const Scene& scene = inputs.scene;
  const double total = inputs.load_ms + inputs.bvh_ms + inputs.primary_ms + frame.total_ms;
  nlohmann::json report = {
      {"provenance", provenance()},
      {"mode", mode_name(frame.mode)},
      {"scene", scene.name},
      {"width", scene.camera.width},
      {"height", scene.camera.height},
      {"vertices", inputs.mesh.positions.size()},
      {"faces", inputs.mesh.triangles.size()},
      {"material", {{"name", scene.material.name}, {"sigma_s_prime", scene.material.sigma_s_prime},
                    {"sigma_a", scene.material.sigma_a}, {"eta", scene.material.eta}}},
      {"lights", scene.lights.size()},
      {"mm_per_unit", scene.mm_per_unit},
      {"stl_count", frame.sss.stl_count},
      {"asl_count", frame.sss.asl_count},
      {"asl_overflow", frame.sss.asl_overflow},
      {"sampling", {{"strategy", frame.sss.sampling}, {"grid_cells", frame.sss.grid_cells},
                    {"virtual_points", frame.sss.virtual_points}, {"stl_capacity", scene.algorithm.stl_capacity},
                    {"asl_capacity", scene.algorithm.asl_capacity}, {"threshold", scene.algorithm.threshold}}},
      {"rd_table", frame.mode == Mode::Reference || frame.mode == Mode::FloatAnalytic
                       ? nlohmann::json{{"analytic", true}}
                       : nlohmann::json{{"size", frame.sss.table_size}, {"range_mm", frame.sss.table_range_mm},
                                        {"footprint", {{"shape", footprint_name(scene.algorithm.footprint)},
                                                       {"sigma_mm", frame.sss.footprint_sigma_mm}}},
                                        {"near_field", {{"from", frame.sss.near_field_radius_mm > 0.0 ? "pixel" : "samples"},
                                                        {"radius_mm", frame.sss.near_field_radius_mm},
                                                        {"reflectance", frame.near_field_reflectance}}}}},
      {"visible_pixels", inputs.pixels.size()},
      {"output_points", frame.output_points},
      {"time_ms", {{"load", inputs.load_ms}, {"bvh", inputs.bvh_ms}, {"primary_rays", inputs.primary_ms},
                   {"pass1", frame.sss.pass1_ms}, {"pass1_stl", frame.sss.stl_ms}, {"pass1_rd_table", frame.sss.rd_table_ms},
                   {"pass1_per_frame", frame.sss.pass1_per_frame_ms}, {"pass2", frame.sss.pass2_ms}, {"shade", frame.shade_ms},
                   {"total", total}}},
  };
  if (frame.mode != Mode::Reference && frame.mode != Mode::FloatAnalytic)
    report["rd_table"].update({{"mapping", table_mapping_name(scene.algorithm.table_mapping)},
                               {"interpolation", scene.algorithm.table_interpolation}});
  if (frame.mode != Mode::Reference && scene.algorithm.table_mapping == hls::TableMapping::LogRadiusSquared)
    report["rd_table"]["log_bins_per_octave"] = 1 << log_mantissa_bits(scene.algorithm);
  if (frame.mode != Mode::Reference) report["sampling"]["spacing"] = frame.sample_spacing;
  if (frame.mode == Mode::Rtl) report["rtl"] = frame.rtl;
  if (frame.mode == Mode::Reference) report["reference"] = frame.sss.reference;
  if ((frame.mode == Mode::Fixed || frame.mode == Mode::Rtl) && profile) {
    report["profile"] = {{"name", profile->name}, {"path", profile->path}, {"lanes", profile->lanes}};
    report["saturation"] = profile->saturation_report();
    report["saturation_total"] = profile->total_saturations();
  }
  return report;
}

}  // namespace sss
