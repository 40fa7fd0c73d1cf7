// libFuzzer target: the mesh loader (PLY ascii, binary little and big endian; OBJ). The first
// byte chooses the format by the file's extension, the rest is the file.
#include "host/scene/mesh.h"
#include "testbench/fuzz/fuzz_input.h"

#include <exception>

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, std::size_t size) {
  if (size == 0) return 0;
  const std::string path = sss::fuzz::write_input(data[0] & 1 ? "input.obj" : "input.ply", data + 1, size - 1);
  try {
    const sss::Mesh mesh = sss::load_mesh(path);
    sss::validate_mesh(mesh, path);
  } catch (const std::exception&) {
  }
  return 0;
}
