// sss: the translucent-rendering pipeline's one executable.
#include "host/cli/commands.h"
#include "host/support/errors.h"
#include "host/support/install_paths.h"
#include "host/support/process_memory.h"
#include "host/support/provenance.h"

#include <cstdio>
#include <exception>
#include <string>
#include <vector>

namespace {

constexpr const char* kUsage =
    "usage: sss COMMAND [options]   (sss COMMAND --help for its options; sss --version)\n\n"
    "commands:\n"
    "  render   render a scene (reference, float, float-analytic or fixed) into images and report.json\n"
    "  bench    time and compare every mode side by side on the same inputs\n"
    "  hls      the kernels' C++ source to XLS IR, pipelined Verilog, lint, Yosys reports and\n"
    "           Verilator co-simulation against the C-simulation\n"
    "  cosim    the same flow (its co-simulation report is DIR/cosim_report.json)\n"
    "  sweep    error and C-simulation time over the speed/accuracy knobs, with plots\n"
    "  fit      derive the smallest hardware (precision profile, sizes) that meets an error bound on a scene\n"
    "  compare  error metrics of one EXR image against another\n"
    "  accuracy the reference against closed forms, and float mode's error for each sample representation\n";

}  // namespace

int main(int argc, char** argv) {
  sss::keep_freed_memory();
  sss::record_command_line(argc, argv);
  const std::vector<std::string> args(argv + 1, argv + argc);
  if (!args.empty() && args[0] == "--version") {
    std::printf("sss %s (commit %s)\nfiles: %s\n", sss::version().c_str(), sss::commit().c_str(), sss::project_root().c_str());
    return 0;
  }
  if (args.empty() || args[0] == "--help" || args[0] == "-h" || args[0] == "help") {
    std::fputs(kUsage, args.empty() ? stderr : stdout);
    return args.empty() ? 2 : 0;
  }
  const std::vector<std::string> rest(args.begin() + 1, args.end());
  try {
    if (args[0] == "render") return sss::render_command(rest);
    if (args[0] == "bench") return sss::bench_command(rest);
    if (args[0] == "hls" || args[0] == "cosim") return sss::hls_command(rest, args[0]);
    if (args[0] == "sweep") return sss::sweep_command(rest);
    if (args[0] == "fit") return sss::fit_command(rest);
    if (args[0] == "compare") return sss::compare_command(rest);
    if (args[0] == "accuracy") return sss::accuracy_command(rest);
    std::fprintf(stderr, "sss: unknown command '%s'\n\n%s", args[0].c_str(), kUsage);
    return 2;
  } catch (const sss::InputError& e) {  // bad input or usage
    std::fprintf(stderr, "sss %s: error: %s\n", args[0].c_str(), e.what());
    return 2;
  } catch (const std::exception& e) {  // an internal failure
    std::fprintf(stderr, "sss %s: error: %s\n", args[0].c_str(), e.what());
    return 1;
  }
}
