#include "host/flow/hls_flow.h"
#include "host/support/provenance.h"

#include "host/accel/kernel_pipeline.h"
#include "host/accel/golden_vectors.h"
#include "host/accel/pipeline_schema.h"
#include "host/flow/traced_units.h"
#include "host/flow/project_script.h"
#include "host/support/content_manifest.h"
#include "host/support/files.h"

#include "hls/xls_ir.h"

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>

namespace sss {

namespace {

nlohmann::json read_json_file(const std::string& path) {
  std::ifstream file(path);
  if (!file) throw std::runtime_error(path + ": cannot open (the HLS flow did not write it)");
  return nlohmann::json::parse(file);
}

}  // namespace

std::string hls_frame_vectors_dir(const std::string& out) { return out + "/vectors/frame"; }

hls::pipeline::Description describe_pipeline(const Scene& scene, const Profile& profile) {
  return hls::pipeline::describe_pipeline(profile.formats, {static_cast<int>(scene.lights.size()),
                                                            static_cast<std::size_t>(scene.algorithm.table_size),
                                                            scene.algorithm.table_interpolation});
}

void run_hls_flow(const std::string& out, const PreparedFrame& model, const Profile& profile, const HlsFlowSettings& settings,
                  const nlohmann::json& frame_info, const nlohmann::json& top_frame) {
  const Scene& scene = model.scene;
  std::fprintf(stderr, "hls: recording the units for scene '%s' with profile '%s'\n", scene.name.c_str(), profile.name.c_str());
  const hls::pipeline::Description description = describe_pipeline(scene, profile);
  const std::vector<TracedUnit> units = trace_units(description, model, profile, settings.vectors, 1);
  // A folder of an earlier run: its results go before anything else is written, so that a run
  // killed on the way leaves no report that looks complete (the flow writes SHA256SUMS last, on
  // success); so do the temporaries of killed writers.
  for (const char* result : {kContentManifest, "hls_report.json", "hls_report.md", "cosim_report.json", "top/rtl_frame.json"})
    std::filesystem::remove(out + "/" + result);
  remove_abandoned_partials(out, true);
  std::filesystem::create_directories(out + "/ir");
  std::filesystem::create_directories(out + "/vectors");
  std::filesystem::create_directories(out + "/top");
  write_text_file(out + "/pipeline.json",
                  pipeline_schema(description, {settings.lanes, profile.asl_depth, scene.algorithm.asl_capacity}).dump(2) + "\n");
  nlohmann::json manifest = {
      {"provenance", provenance()}, {"scene", scene.name}, {"profile", profile.name}, {"clock_ps", settings.clock_ps},
      {"delay_model", settings.delay_model}, {"multiplier_width", settings.multiplier_width}, {"ecp5", settings.ecp5}, {"route_top", settings.route_top},
      {"route_seeds", settings.route_seeds}, {"route_timeout_s", settings.route_timeout_s}, {"cosim", settings.cosim},
      {"rtl_frame", settings.rtl_frame}, {"trace", settings.trace}, {"axi_stream", settings.axi_stream}, {"frame", frame_info},
      {"top_frame", {{"vectors", "vectors/frame"}, {"frame", top_frame}}},
      {"units", nlohmann::json::array()}};
  for (const TracedUnit& traced : units) {
    const std::string& name = traced.unit.name;
    write_text_file(out + "/ir/" + name + ".ir", hls::emit_xls_function(traced.graph, name, name, settings.multiplier_width));
    std::vector<std::vector<hls::Fixed>> inputs, outputs;
    const std::size_t in_count = traced.unit.inputs.size();
    for (const auto& row : traced.vectors) {
      inputs.emplace_back(row.begin(), row.begin() + static_cast<std::ptrdiff_t>(in_count));
      outputs.emplace_back(row.begin() + static_cast<std::ptrdiff_t>(in_count), row.end());
    }
    VectorSetWriter vectors(out + "/vectors/" + name);
    vectors.write_stream("in", fixed_point_stream(traced.unit.inputs, inputs, name + " inputs"));
    vectors.write_stream("out", fixed_point_stream(traced.unit.outputs, outputs, name + " outputs"));
    vectors.finish();
    manifest["units"].push_back({{"name", name}, {"trace_nodes", traced.graph.nodes.size()}, {"vectors", traced.vectors.size()}});
  }
  write_text_file(out + "/flow.json", manifest.dump(2) + "\n");
  run_project_script("xls_flow.py", {out});
}

nlohmann::json rtl_subsurface(const PreparedFrame& inputs, const Profile& profile, const std::string& out,
                              SubsurfaceResult& fixed) {
  HlsFlowSettings settings;
  settings.vectors = 100;  // the IR check's own; the frame is what this run is for
  settings.lanes = profile.lanes;
  settings.ecp5 = false;
  settings.cosim = false;
  settings.rtl_frame = true;
  const Camera& camera = inputs.scene.camera;
  run_hls_flow(out, inputs, profile, settings, {{"scene", inputs.scene.name}},
               {{"width", camera.width}, {"height", camera.height}, {"visible_pixels", inputs.pixels.size()}});

  const VectorSet frame = VectorSet::read(hls_frame_vectors_dir(out));
  const double radiance_scale = frame.manifest.at("notes").at("radiance_scale").get<double>();
  const VectorStream l_sss = VectorSet::read(out + "/top/l_sss").stream("l_sss");
  if (l_sss.rows.size() != fixed.radiance.size())
    throw std::runtime_error("the RTL gave " + std::to_string(l_sss.rows.size()) + " of " + std::to_string(fixed.radiance.size()) +
                             " pixels (" + out + "/top/l_sss)");
  for (std::size_t pixel = 0; pixel < l_sss.rows.size(); ++pixel)
    for (int c = 0; c < 3; ++c) {
      const VectorField& f = l_sss.fields[c];
      const hls::Fixed value(static_cast<int64_t>(l_sss.rows[pixel][c]), f.width, f.frac, f.is_signed);
      fixed.radiance[pixel][c] = radiance_from_kernel(value, radiance_scale);
    }
  nlohmann::json result = read_json_file(out + "/top/rtl_frame.json");
  std::fprintf(stderr, "rtl: %zu pixels from sss_top in %lld cycles (%d lanes), %lld differ from the C-simulation\n",
               l_sss.rows.size(), result["cycles"].get<long long>(), profile.lanes, result["mismatches"].get<long long>());
  return {{"flow_dir", out}, {"cycles", result["cycles"]}, {"mismatches_vs_fixed", result["mismatches"]},
          {"lanes", profile.lanes}, {"slots", result["parameters"]["slots"]}, {"clock_ps", settings.clock_ps}};
}

}  // namespace sss
