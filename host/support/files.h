// Files the host writes: whole or not at all. Header-only (the co-simulation benches use it too).
#pragma once

#include "host/support/errors.h"

#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <stdexcept>
#include <string>
#include <vector>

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

// Proves that the output folder `dir` can be created and written, before any work is done (a
// render or a flow of minutes must not find out at its end that it cannot save its results),
// and leaves nothing behind: the folders it had to create for the probe are removed again.
inline void prepare_output_directory(const std::string& dir) {
  namespace fs = std::filesystem;
  std::vector<fs::path> created;
  for (fs::path p = fs::absolute(dir).lexically_normal(); !p.empty() && !fs::exists(p); p = p.parent_path()) {
    created.push_back(p);
    if (p == p.parent_path()) break;
  }
  std::error_code error;
  fs::create_directories(dir, error);
  const std::string probe = dir + "/.write_test" + std::to_string(getpid());
  const bool writable = !error && fs::is_directory(dir) && static_cast<bool>(std::ofstream(probe));
  fs::remove(probe, error);
  for (const fs::path& p : created) fs::remove(p, error);  // innermost first
  if (!writable)
    throw InputError(dir + ": cannot create or write the output folder" +
                             (fs::exists(dir) && !fs::is_directory(dir) ? std::string(" (it is a file)") : std::string()));
}

}  // namespace sss
