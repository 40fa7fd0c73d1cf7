#include "host/cli/cli.h"
#include "host/support/provenance.h"
#include "host/support/files.h"
#include "host/cli/commands.h"
#include "host/flow/project_script.h"
#include "host/support/install_paths.h"

#include <iostream>

namespace sss {
namespace {

const std::vector<OptionSpec>& sweep_options() {
  static const std::vector<OptionSpec> specs = {
      {"out", "DIR", "output folder (default out/sweep)"},
      {"quick", "", "a small grid at 128x128 that finishes in minutes"},
      {"scene", "S[,S..]", "scene file or built-in name, or several separated by commas (default: default)"},
      {"jobs", "N", "worker processes of the local Dask cluster, configurations rendered at once (default: the cores)"},
      {"scheduler", "ADDRESS", "run the renders and designs on the workers of this Dask scheduler (tcp://HOST:8786)"},
      {"resources", "", "also synthesise each distinct design with the HLS flow (xc7 resources; cached)"},
      {"only", "REGEX", "only the configurations whose name (their folder in DIR/runs) matches REGEX"},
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
                       "reference, as Dask tasks (local worker processes, or a cluster's), resumably, and writes\n"
                       "results.csv, results.json and plots. A configuration that fails is recorded with its\n"
                       "message; the sweep then exits 1.",
                       sweep_options());
    return 0;
  }
  const std::string out = cli.get("out").value_or("out/sweep");
  prepare_output_directory(out);
  std::vector<std::string> script_args = {executable_path(), out, "--scene",
                                          cli.get("scene").value_or("default")};
  script_args.insert(script_args.end(), {"--provenance", provenance().dump()});
  if (cli.has("quick")) script_args.push_back("--quick");
  if (cli.has("resources")) script_args.push_back("--resources");
  if (cli.has("only")) script_args.insert(script_args.end(), {"--only", cli.get("only").value()});
  if (cli.has("jobs")) script_args.insert(script_args.end(), {"--jobs", std::to_string(cli.get_int("jobs", 2))});
  if (cli.has("scheduler")) script_args.insert(script_args.end(), {"--scheduler", cli.get("scheduler").value()});
  run_project_script("sweep.py", script_args);
  return 0;
}

}  // namespace sss
