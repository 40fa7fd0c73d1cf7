// SHA-256 (FIPS 180-4), for the content hashes of cache entries (host/support/content_manifest.h):
// the same digests as `sha256sum` and Python's hashlib, so that either side can check what the
// other wrote.
#pragma once

#include <string>
#include <string_view>

namespace sss {

// The digest of `bytes` as 64 lowercase hex digits.
std::string sha256_hex(std::string_view bytes);

}  // namespace sss
