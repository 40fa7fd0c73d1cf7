// What the fuzz targets share: the parsers read files, so each input is written to a file in a
// private temporary folder first. Every exception is a refusal, which is the correct answer to
// bad input; a crash, a sanitizer report, a leak or a hang is a bug.
#pragma once

#include <unistd.h>

#include <cstdint>
#include <cstdlib>
#include <fstream>
#include <string>

namespace sss::fuzz {

inline const std::string& scratch_dir() {
  static const std::string dir = [] {
    std::string pattern = (std::getenv("TMPDIR") ? std::string(std::getenv("TMPDIR")) : std::string("/tmp")) + "/sss_fuzz_XXXXXX";
    if (!mkdtemp(pattern.data())) std::abort();
    return pattern;
  }();
  return dir;
}

inline std::string write_input(const std::string& name, const uint8_t* data, std::size_t size) {
  const std::string path = scratch_dir() + "/" + name;
  std::ofstream(path, std::ios::binary).write(reinterpret_cast<const char*>(data), static_cast<std::streamsize>(size));
  return path;
}

}  // namespace sss::fuzz
