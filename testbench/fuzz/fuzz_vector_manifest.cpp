// libFuzzer target: the vector set reader (manifest.json and the .hex streams it names, as the
// benches and `render --mode rtl` read them). The input is the manifest, then a line "--", then
// the contents of the one stream file "s.hex" that a manifest may name.
#include "host/support/vector_set.h"
#include "testbench/fuzz/fuzz_input.h"

#include <exception>
#include <string_view>

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, std::size_t size) {
  const std::string_view input(reinterpret_cast<const char*>(data), size);
  const std::size_t split = input.find("\n--\n");
  const std::string_view manifest = input.substr(0, split);
  const std::string_view stream = split == std::string_view::npos ? std::string_view() : input.substr(split + 4);
  sss::fuzz::write_input("manifest.json", reinterpret_cast<const uint8_t*>(manifest.data()), manifest.size());
  sss::fuzz::write_input("s.hex", reinterpret_cast<const uint8_t*>(stream.data()), stream.size());
  try {
    const sss::VectorSet set = sss::VectorSet::read(sss::fuzz::scratch_dir());
    if (set.manifest.contains("streams") && set.manifest["streams"].is_object())
      for (const auto& item : set.manifest["streams"].items()) set.stream(item.key());
  } catch (const std::exception&) {
  }
  return 0;
}
