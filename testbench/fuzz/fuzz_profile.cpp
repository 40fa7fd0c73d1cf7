// libFuzzer target: the precision profile parser (JSON: formats, rsqrt, hardware, defaults).
#include "host/accel/profile.h"
#include "testbench/fuzz/fuzz_input.h"

#include <exception>

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, std::size_t size) {
  const std::string path = sss::fuzz::write_input("profile.json", data, size);
  try {
    sss::load_profile(path);
  } catch (const std::exception&) {
  }
  return 0;
}
