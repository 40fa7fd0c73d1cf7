#include "host/support/install_paths.h"

#include <cstdlib>
#include <filesystem>
#include <stdexcept>
#include <system_error>

namespace sss {

namespace fs = std::filesystem;

std::string project_root() {
  static const std::string root = [] {
    std::error_code error;
    const fs::path executable = fs::read_symlink("/proc/self/exe", error);
    if (!error) {
      const fs::path installed = (executable.parent_path() / SSS_SHARE_FROM_BIN).lexically_normal();
      if (fs::exists(installed / "data" / "materials.json")) return installed.string();
    }
    return std::string(SSS_SOURCE_DIR);
  }();
  return root;
}

std::string executable_path() {
  std::error_code error;
  const fs::path executable = fs::read_symlink("/proc/self/exe", error);
  if (error) throw std::runtime_error("cannot find the sss executable (/proc/self/exe: " + error.message() + ")");
  return executable.string();
}

std::string data_dir() {
  if (const char* dir = std::getenv("SSS_DATA_DIR")) return dir;
  return project_root() + "/data";
}

std::string python_interpreter() {
  if (const char* python = std::getenv("SSS_PYTHON")) return python;
  for (const std::string& root : {project_root(), std::string(SSS_SOURCE_DIR)})
    if (fs::exists(root + "/.venv/bin/python")) return root + "/.venv/bin/python";
  return "python3";
}

}  // namespace sss
