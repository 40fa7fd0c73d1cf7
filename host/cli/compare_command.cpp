// sss compare: the error metrics of one image against another (any two EXR renders of a scene,
// e.g. two reference tolerances), as in render --compare.
#include "host/cli/cli.h"
#include "host/support/errors.h"
#include "host/cli/commands.h"
#include "host/support/metrics.h"
#include "host/render/render.h"

#include <algorithm>
#include <cstdio>
#include <stdexcept>

namespace sss {

int compare_command(const std::vector<std::string>& args) {
  const std::vector<OptionSpec> specs = {
      {"test", "FILE", "the image to judge (EXR)"},
      {"reference", "FILE", "the yardstick image (EXR)"},
      {"json", "FILE", "also write the metrics to FILE"},
      {"diff", "FILE", "also write the false-colour difference |test - reference| as a PNG (full scale, the bright end, = 1/10 of the peak)"},
      {"help", "", "this text"},
  };
  const CommandLine cli(args, specs);
  if (cli.has("help")) {
    std::fputs(usage("compare", "error metrics of one image against a yardstick image", specs).c_str(), stdout);
    return 0;
  }
  if (!cli.has("test") || !cli.has("reference")) throw InputError("compare needs --test FILE and --reference FILE");
  const Image test = read_image(*cli.get("test")), reference = read_image(*cli.get("reference"));
  const ImageError error = image_error(test, reference);
  if (const auto path = cli.get("diff")) {
    write_png(false_colour_difference(test, reference, 0.1f * std::max(peak_value(reference), 1e-30f)), *path, 1.0f);
  }
  const nlohmann::json report = to_json(error);
  if (const auto path = cli.get("json")) write_text_file(*path, report.dump(2) + "\n");
  std::printf("%s\n", report.dump(2).c_str());
  return 0;
}

}  // namespace sss
