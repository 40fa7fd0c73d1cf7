#include "host/cli/bench_table1.h"

#include "hls/pipeline/schedule.h"
#include "host/accel/profile.h"
#include "host/cli/scene_options.h"
#include "host/flow/fit.h"
#include "host/flow/hls_flow.h"
#include "host/physics/shading.h"
#include "host/render/render.h"
#include "host/support/install_paths.h"
#include "host/support/process_memory.h"
#include "host/support/stopwatch.h"

#include <glm/gtc/matrix_transform.hpp>

#include <chrono>
#include <cstdio>
#include <optional>

namespace sss {
namespace {

// A row of the paper's Table 1 (seconds for one 512x512 frame).
struct PaperRow {
  std::string label;
  int lights;
  bool subsurface;
  bool rd_table;
  double seconds;
  int stl, asl;  // 0: the row has none
};

const std::vector<PaperRow>& paper_bunny_rows() {
  static const std::vector<PaperRow> rows = {
      {"without SSS", 1, false, true, 3.497, 0, 0},
      {"with SSS", 1, true, true, 6.775, 1449, 587},
      {"with SSS, without the Rd table", 1, true, false, 47.525, 1449, 587},
      {"2 lights", 2, true, true, 10.427, 1449, 1112},
      {"3 lights", 3, true, true, 12.330, 1449, 1244},
  };
  return rows;
}

// The paper's other meshes, recognised by their vertex counts.
std::optional<PaperRow> paper_mesh_row(std::size_t vertices) {
  if (vertices == 118214) return PaperRow{"Buddha", 1, true, true, 11.787, 1890, 798};
  if (vertices == 262909) return PaperRow{"Lucy", 1, true, true, 14.674, 1413, 653};
  return std::nullopt;
}

Scene bunny_scene(const std::string& mesh, int lights, const Table1Options& options) {
  const std::vector<std::string> args = {"--scene",  data_dir() + "/scenes/bunny.json", "--mesh", mesh,
                                         "--lights", std::to_string(lights),
                                         "--width",  std::to_string(options.width),
                                         "--height", std::to_string(options.height)};
  return scene_from_options(CommandLine(args, with_scene_options({{"help", "", ""}})));
}

// Scales and moves `mesh` (its largest extent onto the bunny's, centre onto centre), so that the
// bunny's camera, lights and mm_per_unit frame it the same way.
glm::mat4 fit_into(const BoundingBox& bunny, const BoundingBox& mesh) {
  const float scale = bunny.largest_extent() / mesh.largest_extent();
  return glm::translate(glm::mat4(1.0f), bunny.centre()) * glm::scale(glm::mat4(1.0f), glm::vec3(scale)) *
         glm::translate(glm::mat4(1.0f), -mesh.centre());
}

struct MeasuredRow {
  std::size_t vertices = 0, pixels = 0;
  int stl = 0, asl = 0;
  double frame_ms = 0.0, pass1_ms = 0.0, pass2_ms = 0.0, peak_mib = 0.0;
};

// One whole frame in float mode (float-analytic without the table; surface terms only without SSS).
MeasuredRow measure_row(const Scene& scene, bool subsurface, bool rd_table) {
  MeasuredRow row;
  reset_peak_resident_memory();
  const auto start = std::chrono::steady_clock::now();
  const PreparedFrame inputs = prepare_frame(scene);
  if (subsurface) {
    const RenderedFrame frame = render_frame(inputs, rd_table ? Mode::Float : Mode::FloatAnalytic);
    row.stl = frame.sss.stl_count, row.asl = frame.sss.asl_count;
    row.pass1_ms = frame.sss.pass1_ms, row.pass2_ms = frame.sss.pass2_ms;
  } else {
    shade_pixels(inputs.pixels, inputs.scene, *inputs.rays);
  }
  row.frame_ms = elapsed_ms(start);
  row.peak_mib = peak_resident_mib();
  row.vertices = inputs.mesh.positions.size(), row.pixels = inputs.pixels.size();
  return row;
}

// The frame's cycles in the top's cycle model (hls/pipeline/schedule.h) with the profile's lanes
// and the nominal unit latencies.
long hardware_cycles(const Scene& scene, const Profile& profile, const MeasuredRow& row) {
  namespace pipeline = hls::pipeline;
  const std::vector<std::string> lane_units = describe_pipeline(scene, profile).units_of(pipeline::Stage::Lane);
  const std::map<std::string, long> latency = nominal_unit_latency();
  long lane_cycles = 0;
  for (const std::string& unit : lane_units) lane_cycles += latency.at(unit);
  const pipeline::TopConfig config{profile.lanes, pipeline::slots_for_lane_latency(static_cast<int>(lane_cycles))};
  return pipeline::frame_cycles(pipeline::top_phases(), latency, lane_units,
                                {row.stl, row.asl, static_cast<long>(row.pixels)}, config)
      .total();
}

std::string count_text(int ours, int paper) {
  if (ours == 0 && paper == 0) return "-";
  return std::to_string(ours) + " (" + (paper ? std::to_string(paper) : "-") + ")";
}

}  // namespace

Table1 run_table1(const Table1Options& options) {
  const std::unique_ptr<Profile> profile = load_profile(options.profile);
  struct Planned {
    PaperRow row;
    std::string mesh;
    bool fitted;
  };
  std::vector<Planned> plan;
  for (const PaperRow& row : paper_bunny_rows()) plan.push_back({row, options.bunny_mesh, false});
  for (const std::string& mesh : options.more_meshes) plan.push_back({PaperRow{mesh, 1, true, true, 0.0, 0, 0}, mesh, true});

  const BoundingBox bunny_box = bounding_box(load_mesh(options.bunny_mesh).positions);
  struct Done {
    PaperRow paper;
    MeasuredRow ours;
    long cycles;  // 0: the hardware has no such configuration
  };
  std::vector<Done> done;
  for (std::size_t i = 0; i < plan.size(); ++i) {
    PaperRow paper = plan[i].row;
    Scene scene = bunny_scene(plan[i].mesh, paper.lights, options);
    if (plan[i].fitted) {
      const Mesh mesh = load_mesh(plan[i].mesh);
      scene.transform = fit_into(bunny_box, bounding_box(mesh.positions));
      if (const auto known = paper_mesh_row(mesh.positions.size())) paper = *known;
    }
    std::fprintf(stderr, "bench: table 1, row %zu of %zu: %s\n", i + 1, plan.size(), paper.label.c_str());
    const MeasuredRow ours = measure_row(scene, paper.subsurface, paper.rd_table);
    // The hardware always reads the table: a row without SSS or without the table has no hardware.
    done.push_back({paper, ours, paper.subsurface && paper.rd_table ? hardware_cycles(scene, *profile, ours) : 0});
  }

  const double ours_with_sss = done[1].ours.frame_ms, paper_with_sss = done[1].paper.seconds;
  nlohmann::json rows = nlohmann::json::array();
  char line[1024];
  std::string table =
      "| row | vertices | lights | STL (paper) | ASL (paper) | float frame | pass 1 / pass 2 | paper | ours / with SSS | "
      "paper / with SSS | paper / ours | hardware frame (model) | peak resident |\n"
      "|---|---|---|---|---|---|---|---|---|---|---|---|---|\n";
  for (std::size_t i = 0; i < done.size(); ++i) {
    const auto& [paper, ours, cycles] = done[i];
    const double hardware_ms = 1e-3 * static_cast<double>(cycles) / options.clock_mhz;
    nlohmann::json json = {{"row", paper.label}, {"mesh", plan[i].mesh}, {"vertices", ours.vertices},
                           {"lights", paper.lights}, {"subsurface", paper.subsurface}, {"rd_table", paper.rd_table},
                           {"visible_pixels", ours.pixels}, {"stl", ours.stl}, {"asl", ours.asl},
                           {"float_frame_ms", ours.frame_ms}, {"pass1_ms", ours.pass1_ms}, {"pass2_ms", ours.pass2_ms},
                           {"ratio_to_with_sss", ours.frame_ms / ours_with_sss}, {"peak_resident_mib", ours.peak_mib}};
    char paper_text[64] = "-", paper_ratio[32] = "-", paper_over_ours[32] = "-", hardware_text[64] = "-", split[64] = "-";
    if (paper.seconds > 0.0) {
      json["paper"] = {{"seconds", paper.seconds}, {"stl", paper.stl}, {"asl", paper.asl},
                       {"ratio_to_with_sss", paper.seconds / paper_with_sss},
                       {"paper_over_ours", 1e3 * paper.seconds / ours.frame_ms}};
      std::snprintf(paper_text, sizeof paper_text, "%.3f s", paper.seconds);
      std::snprintf(paper_ratio, sizeof paper_ratio, "%.2fx", paper.seconds / paper_with_sss);
      std::snprintf(paper_over_ours, sizeof paper_over_ours, "%.0fx", 1e3 * paper.seconds / ours.frame_ms);
    }
    if (cycles > 0) {
      json["hardware"] = {{"cycles", cycles}, {"lanes", profile->lanes}, {"clock_mhz", options.clock_mhz},
                          {"frame_ms", hardware_ms}, {"fps", 1e3 / hardware_ms}};
      std::snprintf(hardware_text, sizeof hardware_text, "%.2f ms (%.0f fps)", hardware_ms, 1e3 / hardware_ms);
    }
    if (paper.subsurface) std::snprintf(split, sizeof split, "%.0f / %.0f ms", ours.pass1_ms, ours.pass2_ms);
    rows.push_back(json);
    std::snprintf(line, sizeof line, "| %s | %zu | %d | %s | %s | %.0f ms | %s | %s | %.2fx | %s | %s | %s | %.0f MiB |\n",
                  paper.label.c_str(), ours.vertices, paper.lights, count_text(ours.stl, paper.stl).c_str(),
                  count_text(ours.asl, paper.asl).c_str(), ours.frame_ms, split, paper_text, ours.frame_ms / ours_with_sss,
                  paper_ratio, paper_over_ours, hardware_text, ours.peak_mib);
    table += line;
  }

  const bool per_row_peak = reset_peak_resident_memory();
  std::snprintf(line, sizeof line,
                "# The paper's Table 1, measured here\n\n"
                "%dx%d; each row a whole frame from the mesh file on (load, BVH, primary rays, pass 1, pass 2, "
                "shading) in float mode, one thread per core here against the paper's Java on one thread of a "
                "Core 2 Quad Q9650. In brackets: the paper's STL and ASL. Hardware frame: the top's cycle model "
                "(hls/pipeline/schedule.h) with profile '%s''s %d lanes, the nominal unit latencies and a %.1f MHz "
                "clock. Peak resident: %s.\n\n",
                options.width, options.height, profile->name.c_str(), profile->lanes, options.clock_mhz,
                per_row_peak ? "the process's peak during the row (VmHWM, reset before each row)"
                             : "the process's peak so far (this kernel does not reset VmHWM)");
  return {{{"width", options.width}, {"height", options.height}, {"profile", profile->name}, {"rows", rows}},
          line + table};
}

}  // namespace sss
