// Where a result came from: the program's version, the source commit it was built from, and the
// command line that produced it. Every report and image the host writes carries it, so that a
// number in a report can be traced back to the code and the invocation that made it.
#pragma once

#include <nlohmann/json.hpp>

#include <string>

namespace sss {

// Kept once, at the start of main, for every report written afterwards.
void record_command_line(int argc, char** argv);

std::string version();  // the CMake project version, e.g. "0.1.0"
std::string commit();   // `git describe --dirty` of the source at build time, or "unknown"
std::string command_line();

// `word` as a POSIX shell needs it typed to get it back unchanged (quoted only where needed).
std::string shell_quoted(const std::string& word);

// {"program": "sss", "version", "commit", "command_line"}.
nlohmann::json provenance();

}  // namespace sss
