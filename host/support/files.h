// Files the host writes: whole or not at all. Header-only (the co-simulation benches use it too).
#pragma once

#include "host/support/errors.h"

#include <signal.h>
#include <unistd.h>

#include <cerrno>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

namespace sss {

// Where this process builds `path` (a file or a folder) before renaming it into place:
// "dir/name.ext" -> "dir/name.partial<pid>.ext". The extension stays last (OpenImageIO picks an
// image's format by it); the process id gives each writer its own, and tells an abandoned one
// apart (remove_abandoned_partials).
inline std::string partial_path(const std::string& path) {
  const std::filesystem::path p(path);
  return (p.parent_path() / (p.stem().string() + ".partial" + std::to_string(getpid()) + p.extension().string())).string();
}

// Writes text to `path` through a temporary file and a rename.
inline void write_text_file(const std::string& path, const std::string& text) {
  const std::string temporary = partial_path(path);
  {
    std::ofstream out(temporary);
    out << text;
    if (!out) throw std::runtime_error(path + ": cannot write");
  }
  std::filesystem::rename(temporary, path);
}

// The writer's process id of a partial_path name ("report.partial4711.json" -> 4711) and the name
// it stands for ("report.json"), or {0, ""} for any other name.
inline std::pair<long, std::string> partial_writer(const std::string& name) {
  const std::size_t at = name.rfind(".partial");
  if (at == std::string::npos) return {0, ""};
  const std::size_t digits = name.find_first_not_of("0123456789", at + 8);
  const std::size_t end = digits == std::string::npos ? name.size() : digits;
  if (end == at + 8 || end - at - 8 > 9 || (end < name.size() && name[end] != '.')) return {0, ""};
  return {std::stol(name.substr(at + 8, end - at - 8)), name.substr(0, at) + name.substr(end)};
}

// Removes what killed writers left in `dir` (and in its subfolders with `recursive`): the files
// and folders with a partial_path name whose process no longer runs; with `of`, only those of
// that name. A live writer's are kept.
inline void remove_abandoned_partials(const std::string& dir, bool recursive, const std::string& of = "") {
  namespace fs = std::filesystem;
  std::error_code error;
  if (!fs::is_directory(dir, error)) return;
  std::vector<fs::path> abandoned, subfolders;
  for (const fs::directory_entry& entry : fs::directory_iterator(dir, error)) {
    const auto [writer, name] = partial_writer(entry.path().filename().string());
    if (writer > 0 && (of.empty() || name == of) && kill(static_cast<pid_t>(writer), 0) != 0 && errno == ESRCH)
      abandoned.push_back(entry.path());
    else if (recursive && entry.is_directory(error) && !entry.is_symlink(error)) subfolders.push_back(entry.path());
  }
  for (const fs::path& p : abandoned) fs::remove_all(p, error);
  for (const fs::path& p : subfolders) remove_abandoned_partials(p.string(), true, of);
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
  // Another process preparing a sibling folder (the sweep's tasks run side by side) may remove a
  // parent it created for its own probe while this one creates inside it: try again then.
  for (int attempt = 0; attempt < 5; ++attempt) {
    error.clear();
    fs::create_directories(dir, error);
    if (error != std::errc::no_such_file_or_directory) break;
  }
  const std::string probe = dir + "/.write_test" + std::to_string(getpid());
  const bool writable = !error && fs::is_directory(dir) && static_cast<bool>(std::ofstream(probe));
  fs::remove(probe, error);
  for (const fs::path& p : created) fs::remove(p, error);  // innermost first
  if (!writable)
    throw InputError(dir + ": cannot create or write the output folder" +
                             (fs::exists(dir) && !fs::is_directory(dir) ? std::string(" (it is a file)") : std::string()));
}

}  // namespace sss
