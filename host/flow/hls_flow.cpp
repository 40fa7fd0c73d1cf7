#include "host/flow/hls_flow.h"

#include "host/accel/kernel_pipeline.h"
#include "host/flow/kernel_designs.h"
#include "host/flow/project_script.h"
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

void run_hls_flow(const std::string& out, const FrameInputs& model, const Profile& profile, const HlsFlowSettings& settings,
                  const nlohmann::json& frame_info, const nlohmann::json& top_frame) {
  const Scene& scene = model.scene;
  std::fprintf(stderr, "hls: recording the kernels for scene '%s' with profile '%s'\n", scene.name.c_str(), profile.name.c_str());
  const std::vector<KernelDesign> designs = trace_kernels(model, profile, settings.vectors, 1);
  std::filesystem::create_directories(out + "/ir");
  std::filesystem::create_directories(out + "/vectors");
  std::filesystem::create_directories(out + "/top");
  nlohmann::json manifest = {
      {"scene", scene.name}, {"profile", profile.name}, {"clock_ps", settings.clock_ps},
      {"delay_model", settings.delay_model}, {"lanes", settings.lanes}, {"ecp5", settings.ecp5}, {"cosim", settings.cosim},
      {"rtl_frame", settings.rtl_frame}, {"frame", frame_info},
      {"top", {{"asl_depth", profile.asl_depth}, {"asl_capacity", scene.algorithm.asl_capacity},
               {"frame_vectors", "vectors/frame"}, {"frame", top_frame}}},
      {"kernels", nlohmann::json::array()}};
  for (const KernelDesign& design : designs) {
    write_text_file(out + "/ir/" + design.name + ".ir", hls::emit_xls_stream(design.graph, design.name, design.name));
    write_text_file(out + "/vectors/" + design.name + ".json", design.vectors_json().dump() + "\n");
    manifest["kernels"].push_back({{"name", design.name}, {"description", design.description},
                                   {"trace_nodes", design.graph.nodes.size()}, {"vectors", design.vectors.size()}});
  }
  write_text_file(out + "/flow.json", manifest.dump(2) + "\n");
  run_project_script("xls_flow.py", {out});
}

nlohmann::json rtl_subsurface(const FrameInputs& inputs, const Profile& profile, const std::string& out,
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

  const nlohmann::json manifest = read_json_file(hls_frame_vectors_dir(out) + "/manifest.json");
  const nlohmann::json& fields = manifest["streams"]["accumulator_out"]["fields"];
  const double radiance_scale = manifest["notes"]["radiance_scale"].get<double>();
  std::ifstream words(out + "/top/l_sss.hex");
  std::size_t pixel = 0;
  for (std::string line; std::getline(words, line) && pixel < fixed.radiance.size(); ++pixel) {
    std::istringstream row(line);
    for (int c = 0; c < 3; ++c) {
      std::string word;
      if (!(row >> word)) throw std::runtime_error(out + "/top/l_sss.hex: line " + std::to_string(pixel + 1) + " has fewer than 3 words");
      const nlohmann::json& f = fields[c];
      const hls::Fixed value(static_cast<int64_t>(std::stoull(word, nullptr, 16)), f["width"].get<int>(), f["frac"].get<int>(),
                             f["signed"].get<bool>());
      fixed.radiance[pixel][c] = radiance_from_kernel(value, radiance_scale);
    }
  }
  if (pixel != fixed.radiance.size())
    throw std::runtime_error("the RTL gave " + std::to_string(pixel) + " of " + std::to_string(fixed.radiance.size()) +
                             " pixels (" + out + "/top/l_sss.hex)");
  nlohmann::json result = read_json_file(out + "/top/rtl_frame.json");
  std::fprintf(stderr, "rtl: %zu pixels from sss_top in %lld cycles (%d lanes), %lld differ from the C-simulation\n",
               pixel, result["cycles"].get<long long>(), profile.lanes, result["mismatches"].get<long long>());
  return {{"flow_dir", out}, {"cycles", result["cycles"]}, {"mismatches_vs_fixed", result["mismatches"]},
          {"lanes", profile.lanes}, {"slots", result["parameters"]["slots"]}, {"clock_ps", settings.clock_ps}};
}

}  // namespace sss
