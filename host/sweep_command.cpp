#include "host/cli.h"
#include "host/commands.h"

#include <unistd.h>

#include <climits>
#include <cstdio>
#include <cstdlib>
#include <iostream>

namespace sss {
namespace {

const std::vector<OptionSpec>& sweep_options() {
  static const std::vector<OptionSpec> specs = {
      {"out", "DIR", "output folder (default out/sweep)"},
      {"quick", "", "a small grid at 128x128 that finishes in minutes"},
      {"scene", "FILE|NAME", "scene (default: default)"},
      {"jobs", "N", "configurations rendered at once (default: the cores)"},
      {"resources", "", "also synthesise each distinct design with the HLS flow (xc7 resources; cached)"},
      {"help", "", "this text"},
  };
  return specs;
}

}  // namespace

int sweep_command(const std::vector<std::string>& args) {
  const CommandLine cli(args, sweep_options());
  if (cli.has("help")) {
    std::cout << usage("sweep",
                       "Renders the scene over the knobs that trade speed for accuracy (Rd table size,\n"
                       "mapping, interpolation, STL size, threshold, fixed-point profile) against one\n"
                       "reference, in parallel and resumably, and writes results.csv, results.json and plots.",
                       sweep_options());
    return 0;
  }
  char self[PATH_MAX] = {};
  if (readlink("/proc/self/exe", self, sizeof self - 1) <= 0) throw std::runtime_error("cannot find the sss executable");
  const std::string source = SSS_SOURCE_DIR;
  std::string command = "\"" + source + "/.venv/bin/python\" \"" + source + "/scripts/sweep.py\" \"" + self + "\" \"" +
                        cli.get("out").value_or("out/sweep") + "\" --scene \"" + cli.get("scene").value_or("default") + "\"";
  if (cli.has("quick")) command += " --quick";
  if (cli.has("resources")) command += " --resources";
  if (cli.has("jobs")) command += " --jobs " + std::to_string(cli.get_int("jobs", 2));
  const int status = std::system(command.c_str());
  if (status != 0) throw std::runtime_error("the sweep failed (scripts/sweep.py, exit status " + std::to_string(status) + ")");
  return 0;
}

}  // namespace sss
