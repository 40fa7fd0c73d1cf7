#include "host/render/render_page.h"

#include "host/support/files.h"
#include "host/support/image_io.h"

#include <cstdio>
#include <sstream>

namespace sss {

nlohmann::json write_difference_images(const RenderedFrame& frame, const RenderedFrame& yardstick, const std::string& dir) {
  nlohmann::json scales;
  const auto write = [&](const char* part, const Image& test, const Image& reference) {
    const float full_scale = 0.1f * std::max(peak_value(reference), 1e-30f);
    write_png(false_colour_difference(test, reference, full_scale), dir + "/diff_" + part + ".png", 1.0f);
    write_colour_bar_svg(dir + "/colour_bar_" + std::string(part) + ".svg", full_scale,
                         "|difference| (largest channel, linear radiance)");
    scales[part] = full_scale;
  };
  write("beauty", frame.beauty, yardstick.beauty);
  write("sss", frame.subsurface, yardstick.subsurface);
  return scales;
}

namespace {

std::string number(const nlohmann::json& value, const char* format) {
  if (value.is_null()) return "identical";
  char text[64];
  std::snprintf(text, sizeof text, format, value.get<double>());
  return text;
}

}  // namespace

void write_render_page(const std::string& dir, const nlohmann::json& report) {
  std::ostringstream page;
  const std::string mode = report["mode"];
  page << "# " << report["scene"].get<std::string>() << " in " << mode << " mode\n\n"
       << report["width"] << " x " << report["height"] << " pixels, " << report["visible_pixels"] << " visible; STL "
       << report["stl_count"] << ", ASL " << report["asl_count"] << "; " << number(report["time_ms"]["total"], "%.0f")
       << " ms.  \nsss " << report["provenance"]["version"].get<std::string>() << ", commit "
       << report["provenance"]["commit"].get<std::string>() << ": `" << report["provenance"]["command_line"].get<std::string>()
       << "`\n\n";
  if (!report.contains("compare")) {
    page << "| beauty | surface terms only |\n|---|---|\n| ![beauty](beauty.png) | ![surface](surface.png) |\n";
    write_text_file(dir + "/report.md", page.str());
    return;
  }
  const nlohmann::json& compare = report["compare"];
  const std::string yardstick = compare["mode"];
  page << "| " << mode << " | " << yardstick << " |\n|---|---|\n| ![" << mode << "](beauty.png) | ![" << yardstick
       << "](compare_" << yardstick << "/beauty.png) |\n\n"
       << "## Differences\n\n|" << mode << " - " << yardstick << ", beauty | " << mode << " - " << yardstick
       << ", subsurface term |\n|---|---|\n| ![beauty difference](diff_beauty.png) | ![subsurface difference](diff_sss.png) |\n"
       << "| ![colour bar](colour_bar_beauty.svg) | ![colour bar](colour_bar_sss.svg) |\n\n"
       << "Full scale (the bright end) is a tenth of the " << yardstick << "'s peak: "
       << number(compare["diff_full_scale"]["beauty"], "%.4g") << " (beauty), " << number(compare["diff_full_scale"]["sss"], "%.4g")
       << " (subsurface term).\n\n## Against " << yardstick << "\n\n"
       << "| image | PSNR (dB) | rel. RMSE | per-pixel rel. error p50 | p99 | max |\n|---|---|---|---|---|---|\n";
  for (const char* part : {"beauty", "sss"}) {
    const nlohmann::json& e = compare[part];
    page << "| " << (std::string(part) == "sss" ? "subsurface term" : "beauty") << " | " << number(e["psnr_db"], "%.2f")
         << " | " << number(e["rel_rmse"], "%.4f") << " | " << number(e["rel_error"]["p50"], "%.4f") << " | "
         << number(e["rel_error"]["p99"], "%.4f") << " | " << number(e["rel_error"]["max"], "%.4f") << " |\n";
  }
  page << "\nThe per-pixel relative error counts the pixels above 1 % of the " << yardstick << "'s peak.\n";
  write_text_file(dir + "/report.md", page.str());
}

}  // namespace sss
