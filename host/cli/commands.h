// The subcommands of the sss executable. Each returns the process exit code.
#pragma once

#include <string>
#include <vector>

namespace sss {

int render_command(const std::vector<std::string>& args);

int bench_command(const std::vector<std::string>& args);
// `command` is the name it was called by ("hls" or "cosim"), for its usage text.
int hls_command(const std::vector<std::string>& args, const std::string& command = "hls");
int sweep_command(const std::vector<std::string>& args);
int fit_command(const std::vector<std::string>& args);
int compare_command(const std::vector<std::string>& args);
int accuracy_command(const std::vector<std::string>& args);

}  // namespace sss
