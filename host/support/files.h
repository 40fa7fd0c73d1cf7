// Files the host writes: whole or not at all. Header-only (the co-simulation benches use it too).
#pragma once

#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <stdexcept>
#include <string>

namespace sss {

// Writes text to `path` through a temporary file and a rename.
inline void write_text_file(const std::string& path, const std::string& text) {
  const std::string temporary = path + ".partial" + std::to_string(getpid());  // one per writer
  {
    std::ofstream out(temporary);
    out << text;
    if (!out) throw std::runtime_error(path + ": cannot write");
  }
  std::filesystem::rename(temporary, path);
}

}  // namespace sss
