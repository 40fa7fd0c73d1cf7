// Files the host writes: whole or not at all. Header-only (the co-simulation benches use it too).
#pragma once

#include "host/support/errors.h"

#include <unistd.h>

#include <cstdint>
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

// Limits on inputs, checked before anything is allocated for them (README "Limits").
inline constexpr std::uintmax_t kMaxJsonFileBytes = 1u << 20;       // a scene, profile or materials file
inline constexpr std::uintmax_t kMaxManifestBytes = 16u << 20;      // a vector set's manifest.json
inline constexpr std::uintmax_t kMaxMeshFileBytes = 2ull << 30;     // a PLY or OBJ mesh
inline constexpr std::size_t kMaxLights = 256;                      // lights in one scene

// The whole of the text file `path`, refused before anything is allocated when it is larger than
// `max_bytes` (the documented limit of the input it holds, README "Limits"); `what` names it.
inline std::string read_text_file(const std::string& path, std::uintmax_t max_bytes, const std::string& what) {
  std::error_code error;
  const std::uintmax_t size = std::filesystem::file_size(path, error);
  std::ifstream in(path, std::ios::binary);
  if (error || !in) throw InputError(path + ": cannot open the " + what);
  if (size > max_bytes)
    throw InputError(path + ": the " + what + " is " + std::to_string(size) + " bytes, more than the limit of " +
                     std::to_string(max_bytes));
  std::string text(static_cast<std::size_t>(size), '\0');
  in.read(text.data(), static_cast<std::streamsize>(size));
  if (static_cast<std::uintmax_t>(in.gcount()) != size) throw InputError(path + ": cannot read the " + what);
  return text;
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
