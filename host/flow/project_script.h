// The flow's Python side (scripts/), run from C++ entry points (`sss hls`, `sss sweep`).
#pragma once

#include <string>
#include <vector>

namespace sss {

// Runs scripts/SCRIPT with the project's .venv Python and `args` (each quoted); throws naming the
// script and its exit status when it fails.
void run_project_script(const std::string& script, const std::vector<std::string>& args);

}  // namespace sss
