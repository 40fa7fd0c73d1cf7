// libFuzzer target: the scene file parser (JSON: mesh or shape, material, lights, camera,
// algorithm), up to the Scene it describes; the mesh it names is not loaded (fuzz_mesh does that).
#include "host/scene/scene.h"
#include "testbench/fuzz/fuzz_input.h"

#include <exception>

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, std::size_t size) {
  const std::string path = sss::fuzz::write_input("scene.json", data, size);
  try {
    sss::parse_scene(sss::read_scene_source(path));
  } catch (const std::exception&) {
  }
  return 0;
}
