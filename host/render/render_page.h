// What a person looks at after `sss render`: the difference images with their colour bars, and
// DIR/report.md, one page with the beauty image, the yardstick's, the differences and the numbers.
#pragma once

#include "host/render/render.h"

#include <nlohmann/json.hpp>

#include <string>

namespace sss {

// DIR/diff_beauty.png and DIR/diff_sss.png, |frame - yardstick| in false colour with full scale a
// tenth of the yardstick's peak, and their colour bars DIR/colour_bar_{beauty,sss}.svg. Returns
// the full scales {"beauty", "sss"}.
nlohmann::json write_difference_images(const RenderedFrame& frame, const RenderedFrame& yardstick, const std::string& dir);

// DIR/report.md from the frame's report.json content (`report`, with "compare" when the frame
// was compared with a yardstick in DIR/compare_<mode>/).
void write_render_page(const std::string& dir, const nlohmann::json& report);

}  // namespace sss
