#include "host/support/provenance.h"

#include "sss_build_info.h"  // SSS_COMMIT, generated at build time (cmake/build_info.cmake)

namespace sss {

namespace {

std::string& recorded_command_line() {
  static std::string line;
  return line;
}

}  // namespace

std::string shell_quoted(const std::string& word) {
  if (!word.empty() && word.find_first_not_of("abcdefghijklmnopqrstuvwxyzABCDEFGHIJKLMNOPQRSTUVWXYZ0123456789-_./=:,+@%") ==
                           std::string::npos)
    return word;
  std::string quoted = "'";
  for (const char c : word) quoted += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return quoted + "'";
}

void record_command_line(int argc, char** argv) {
  std::string line;
  for (int i = 0; i < argc; ++i) {
    if (i) line += ' ';
    line += shell_quoted(argv[i]);
  }
  recorded_command_line() = line;
}

std::string version() { return SSS_VERSION; }
std::string commit() { return SSS_COMMIT; }
std::string command_line() { return recorded_command_line(); }

nlohmann::json provenance() {
  return {{"program", "sss"}, {"version", version()}, {"commit", commit()}, {"command_line", command_line()}};
}

}  // namespace sss
