// Files the host writes: whole or not at all.
#pragma once

#include <string>

namespace sss {

// Writes text to `path` through a temporary file and a rename.
void write_text_file(const std::string& path, const std::string& text);

}  // namespace sss
