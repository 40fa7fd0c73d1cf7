#include "host/support/files.h"

#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <stdexcept>

namespace sss {

void write_text_file(const std::string& path, const std::string& text) {
  const std::string temporary = path + ".partial" + std::to_string(getpid());  // one per writer
  {
    std::ofstream out(temporary);
    out << text;
    if (!out) throw std::runtime_error(path + ": cannot write");
  }
  std::filesystem::rename(temporary, path);
}

}  // namespace sss
