#include "host/support/content_manifest.h"

#include "host/support/files.h"
#include "host/support/sha256.h"

#include <filesystem>
#include <fstream>
#include <sstream>

namespace sss {

namespace {

std::optional<std::string> file_bytes(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return std::nullopt;
  std::ostringstream bytes;
  bytes << in.rdbuf();
  return bytes.str();
}

}  // namespace

void write_content_manifest(const std::string& dir, const std::vector<std::string>& names) {
  std::string manifest;
  for (const std::string& name : names) {
    const std::optional<std::string> bytes = file_bytes(dir + "/" + name);
    if (!bytes) throw std::runtime_error(dir + "/" + name + ": cannot read it for " + kContentManifest);
    manifest += sha256_hex(*bytes) + "  " + name + "\n";
  }
  write_text_file(dir + "/" + kContentManifest, manifest);
}

std::optional<std::string> content_manifest_problem(const std::string& dir) {
  const std::optional<std::string> manifest = file_bytes(dir + "/" + kContentManifest);
  if (!manifest) return std::string("no ") + kContentManifest;
  std::istringstream lines(*manifest);
  std::string line;
  int listed = 0;
  while (std::getline(lines, line)) {
    // "<64 hex digits><two spaces><name>", as sha256sum writes it.
    if (line.size() < 67 || line.compare(64, 2, "  ") != 0) return std::string(kContentManifest) + ": a malformed line";
    const std::string name = line.substr(66);
    const std::optional<std::string> bytes = file_bytes(dir + "/" + name);
    if (!bytes) return name + ": missing";
    if (sha256_hex(*bytes) != line.substr(0, 64)) return name + ": its content differs from " + kContentManifest;
    ++listed;
  }
  if (listed == 0) return std::string(kContentManifest) + ": lists no file";
  return std::nullopt;
}

}  // namespace sss
