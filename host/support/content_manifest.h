// A folder's content manifest: DIR/SHA256SUMS, one "<sha256>  <name>" line per result file (the
// format of `sha256sum`, so `sha256sum -c SHA256SUMS` checks it by hand too). It is written after
// every file it lists, so a folder with a manifest is complete; a reader that reuses the folder
// (a cached render, a cached design) first checks every digest, so a damaged or half-written entry
// is rebuilt instead of trusted. scripts/flow/files.py writes and checks the same format.
#pragma once

#include <optional>
#include <string>
#include <vector>

namespace sss {

inline constexpr const char* kContentManifest = "SHA256SUMS";

// Writes DIR/SHA256SUMS over the files `names` (relative to `dir`), which must all exist.
void write_content_manifest(const std::string& dir, const std::vector<std::string>& names);

// Why DIR cannot be trusted ("no SHA256SUMS", "sss.exr: missing", "report.json: its content
// differs from SHA256SUMS", ...), or nothing when every file it lists has its recorded digest.
std::optional<std::string> content_manifest_problem(const std::string& dir);

}  // namespace sss
