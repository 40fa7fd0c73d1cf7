// sss accuracy: the yardstick and the paper's modes measured against closed forms and the
// converged reference (README "Accuracy"): the lit slab per pixel, and float mode's per-pixel SSS
// error on a coarsely sampled slab, the marble sphere, the default scene and the bunny, for each
// way of representing a sample (point or footprint, relaxed or not, the near field from the
// samples or the pixel, more samples).
#include "host/cli/cli.h"
#include "host/support/errors.h"
#include "host/support/files.h"
#include "host/support/provenance.h"
#include "host/support/install_paths.h"
#include "host/cli/commands.h"
#include "host/physics/dipole.h"
#include "host/support/metrics.h"
#include "host/render/render.h"

#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <functional>
#include <iostream>

namespace sss {
namespace {

using Edit = std::function<void(nlohmann::json&)>;

Scene scene_with(const std::string& name_or_path, const Edit& edit) {
  SceneSource source = read_scene_source(name_or_path);
  if (edit) edit(source.root);
  return parse_scene(source);
}

// A square slab `size` mm wide lit head-on, seen head-on from far away (Ft(cos phi) = Ft(1)).
Edit slab(const std::string& material, double size_mm, double thickness_mm, int resolution, int pixels, double view_mm) {
  return [=](nlohmann::json& root) {
    root["shape"] = {{"type", "slab"}, {"size", size_mm}, {"thickness", thickness_mm}, {"resolution", resolution}};
    root["material"] = material;
    root["lights"] = nlohmann::json::array({{{"type", "directional"}, {"direction", {0, 0, -1}}, {"intensity", {1, 1, 1}}}});
    const double distance = 1e5;
    root["camera"] = {{"eye", {0, 0, distance}}, {"target", {0, 0, 0}}, {"up", {0, 1, 0}},
                      {"fov_y", 2.0 * std::atan(view_mm / distance) * 180.0 / std::numbers::pi},
                      {"width", pixels}, {"height", pixels}};
  };
}

// The largest relative distance of the lit face's pixels from the closed form, over the pixels
// whose edge truncation (the reflectance beyond the nearest edge) is below `within` of the total:
// B lies between E * Rd within the distance to the edge and E * Rd_total, E = Ft(1) I.
struct SlabCheck {
  double worst = 0.0;
  int pixels = 0;
};
SlabCheck slab_check(const PreparedFrame& inputs, const RenderedFrame& frame, double size_mm, double within) {
  const Material& m = inputs.scene.material;
  const double ft = 1.0 - std::pow((m.eta - 1.0) / (m.eta + 1.0), 2.0);
  const std::array<DipoleChannel, 3> channels = dipole_channels(m);
  SlabCheck check;
  for (std::size_t p = 0; p < inputs.pixels.size(); ++p) {
    const glm::vec3 x = inputs.pixels[p].position * static_cast<float>(inputs.scene.mm_per_unit);
    if (inputs.pixels[p].normal.z < 0.99f) continue;  // the lit face only
    const double edge = 0.5 * size_mm - std::max(std::abs(x.x), std::abs(x.y));
    bool counted = false;
    for (int c = 0; c < 3; ++c) {
      const double total = dipole_reflectance_within(channels[c], INFINITY);
      if (dipole_reflectance_within(channels[c], edge) < (1.0 - within) * total) continue;
      const double expected = ft * ft * total / std::numbers::pi;
      check.worst = std::max(check.worst, std::abs(frame.subsurface.pixels[inputs.pixels[p].pixel][c] - expected) / expected);
      counted = true;
    }
    check.pixels += counted;
  }
  return check;
}

struct Variant {
  std::string name;
  Edit edit;
};

}  // namespace

int accuracy_command(const std::vector<std::string>& args) {
  const std::vector<OptionSpec> specs = {
      {"mesh", "FILE", "also measure data/scenes/bunny.json with this mesh (the Stanford bunny)"},
      {"width", "N", "image size of the sphere, default and bunny scenes (default 256)"},
      {"out", "DIR", "where accuracy.json and accuracy.md go (default out/accuracy)"},
      {"help", "", "this text"},
  };
  const CommandLine cli(args, specs);
  if (cli.has("help")) {
    std::cout << usage("accuracy",
                       "Measures the converged reference against the lit slab's closed form, and float mode's\n"
                       "per-pixel SSS error against the reference for each sample representation.",
                       specs);
    return 0;
  }
  const int size = cli.get_int("width", 256);
  if (size < 16 || size > 4096) throw InputError("--width must be in [16, 4096]");
  const std::string out = cli.get("out").value_or("out/accuracy");
  prepare_output_directory(out);
  if (const auto mesh = cli.get("mesh"); mesh && !std::filesystem::exists(*mesh))
    throw InputError(*mesh + ": no such mesh file");
  nlohmann::json report = {{"provenance", provenance()}, {"slab_reference", nlohmann::json::array()}, {"float", nlohmann::json::array()}};
  std::string md = "# sss accuracy\n\n## The reference against the lit slab's closed form\n\n"
                   "Largest |L_sss - Ft(1)^2 I Rd_total / pi| / that, over the lit face's pixels whose edge "
                   "truncation is below 0.1 %.\n\n| material | mesh cell mm | pixels | largest deviation | "
                   "estimated (p99) | time |\n|---|---|---|---|---|---|\n";

  // 1. The reference against the closed form, on a mesh finer and one 4x coarser than the mean free path.
  struct SlabCase {
    std::string material;
    double size_mm;
    int fine, coarse;
  };
  for (const SlabCase& s : {SlabCase{"marble", 100.0, 440, 55}, SlabCase{"skin1", 60.0, 92, 12},
                            SlabCase{"skimmilk", 220.0, 300, 39}}) {
    for (int resolution : {s.fine, s.coarse}) {
      const Scene scene = scene_with("slab", slab(s.material, s.size_mm, 5.0, resolution, 24, 0.25 * s.size_mm));
      const PreparedFrame inputs = prepare_frame(scene);
      const RenderedFrame frame = render_frame(inputs, Mode::Reference);
      const SlabCheck check = slab_check(inputs, frame, s.size_mm, 0.001);
      const double estimated = frame.sss.reference["estimated_rel_error"]["p99"].get<double>();
      char line[256];
      std::snprintf(line, sizeof line, "| %s | %.2f | %d | %.4f %% | %.3f %% | %.1f s |\n", s.material.c_str(),
                    s.size_mm / resolution, check.pixels, 100.0 * check.worst, 100.0 * estimated, frame.total_ms / 1e3);
      md += line;
      report["slab_reference"].push_back({{"material", s.material}, {"cell_mm", s.size_mm / resolution},
                                          {"pixels", check.pixels}, {"max_rel_deviation", check.worst},
                                          {"estimated_rel_error_p99", estimated}, {"ms", frame.total_ms}});
      std::fprintf(stderr, "accuracy: %s slab, cells %.2f mm: %.4f %%\n", s.material.c_str(), s.size_mm / resolution,
                   100.0 * check.worst);
    }
  }

  // 2. Float mode, STL 2048, against the reference: each sample representation.
  const std::vector<Variant> variants = {
      {"point, as picked", [](nlohmann::json& r) { r["algorithm"]["footprint"] = "point"; r["algorithm"]["relaxation_steps"] = 0; }},
      {"point, relaxed", [](nlohmann::json& r) { r["algorithm"]["footprint"] = "point"; }},
      {"footprint, as picked", [](nlohmann::json& r) { r["algorithm"]["relaxation_steps"] = 0; }},
      {"footprint, relaxed, near field from the samples", [](nlohmann::json& r) { r["algorithm"]["near_field"] = "samples"; }},
      {"footprint, relaxed, one occlusion ray a sample", [](nlohmann::json& r) { r["algorithm"]["coverage_rays"] = 1; }},
      {"footprint, relaxed (default)", [](nlohmann::json&) {}},
      {"footprint, relaxed, random pick", [](nlohmann::json& r) { r["algorithm"]["sampling"] = "random"; }},
      {"point, 4x samples (STL 8192)", [](nlohmann::json& r) {
         r["algorithm"]["footprint"] = "point";
         r["algorithm"]["stl_capacity"] = 8192;
         r["algorithm"]["asl_capacity"] = 8192;
       }},
  };
  struct FloatCase {
    std::string label, scene;
    Edit edit;
    double slab_size_mm;  // > 0: also the closed-form check
  };
  // Marble slab 51.2 mm wide, 1.83 mm thick: 2048 samples over its surface are 1.83 mm apart, 4x
  // marble's longest mean free path (red, 0.456 mm). On a mesh of that very grid, and on a fine
  // mesh (0.2 mm) that the STL subsamples.
  auto image = [size](nlohmann::json& root) {
    root["camera"]["width"] = size;
    root["camera"]["height"] = size;
  };
  std::vector<FloatCase> cases = {
      {"marble slab, grid mesh at 4x the mean free path", "slab", slab("marble", 51.2, 1.83, 28, 64, 25.6), 51.2},
      {"marble slab, fine mesh subsampled to 4x the mean free path", "slab", slab("marble", 51.2, 1.83, 256, 64, 25.6), 51.2},
      {"marble sphere (built-in)", "sphere", image, 0.0},
      {"default scene", "default", image, 0.0},
  };
  if (const auto mesh = cli.get("mesh"))
    cases.push_back({"bunny", data_dir() + "/scenes/bunny.json", [image, mesh](nlohmann::json& root) {
                       image(root);
                       root["mesh"] = std::filesystem::absolute(*mesh).string();
                     }, 0.0});
  md += "\n## Float mode against the converged reference\n\nPer-pixel relative error of the SSS term over the "
        "pixels above 1 % of its peak (p50 / p99 / max), STL 2048 unless named; slabs also the largest deviation "
        "from the closed form over the pixels whose edge truncation is below 1 %.\n\n| scene | samples | spacing mm "
        "| sigma mm | p50 | p99 | max | closed form |\n|---|---|---|---|---|---|---|---|\n";
  for (const FloatCase& c : cases) {
    const Scene base = scene_with(c.scene, c.edit);
    const PreparedFrame inputs = prepare_frame(base);
    std::fprintf(stderr, "accuracy: %s (reference)\n", c.label.c_str());
    const RenderedFrame reference = render_frame(inputs, Mode::Reference);
    for (const Variant& v : variants) {
      PreparedFrame variant_inputs = prepare_frame(scene_with(c.scene, [&](nlohmann::json& root) {
        c.edit(root);
        v.edit(root);
      }));
      const RenderedFrame frame = render_frame(variant_inputs, Mode::Float);
      const ImageError error = image_error(frame.subsurface, reference.subsurface);
      const double area = frame.sss.mean_sample_spacing_mm;
      std::string closed = "-";
      nlohmann::json row = {{"scene", c.label}, {"variant", v.name}, {"spacing_mm", area},
                            {"footprint_sigma_mm", frame.sss.footprint_sigma_mm}, {"sss", to_json(error)}};
      if (c.slab_size_mm > 0.0) {
        const SlabCheck check = slab_check(variant_inputs, frame, c.slab_size_mm, 0.01);
        char text[32];
        std::snprintf(text, sizeof text, "%.2f %%", 100.0 * check.worst);
        closed = text;
        row["closed_form_max_rel_deviation"] = check.worst;
      }
      char line[384];
      std::snprintf(line, sizeof line, "| %s | %s | %.2f | %.2f | %.2f %% | %.2f %% | %.2f %% | %s |\n", c.label.c_str(),
                    v.name.c_str(), area, frame.sss.footprint_sigma_mm, 100.0 * error.rel_p50, 100.0 * error.rel_p99,
                    100.0 * error.rel_max, closed.c_str());
      md += line;
      report["float"].push_back(row);
    }
  }
  std::filesystem::create_directories(out);
  write_text_file(out + "/accuracy.json", report.dump(2) + "\n");
  write_text_file(out + "/accuracy.md", md);
  std::fputs(md.c_str(), stdout);
  std::printf("wrote %s/accuracy.json and %s/accuracy.md\n", out.c_str(), out.c_str());
  return 0;
}

}  // namespace sss
