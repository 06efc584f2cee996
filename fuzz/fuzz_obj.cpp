// read_mesh (mesh_io.hpp) on a .obj: tinyobjloader's parser (instrumented, see CMakeLists.txt)
// and our polygon fanning and index checks. `mtllib` names resolve inside the scratch directory,
// where no material file exists.
#include "fuzz_common.hpp"
#include "inspect3d/core/mesh.hpp"
#include "inspect3d/core/mesh_io.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, size_t size) {
  using namespace inspect3d;
  const auto path = fuzz::write_scratch("input.obj", data, size);
  fuzz::ignoring_input_errors(path, [&] { fuzz::check_mesh(read_mesh(path)); });
  return 0;
}
