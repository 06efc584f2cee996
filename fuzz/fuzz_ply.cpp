// read_ply (ply.hpp) on arbitrary bytes: ASCII and binary headers and data, point clouds with
// their attributes and faces. read_mesh(".ply") is read_ply plus a move, so it is covered here.
#include "fuzz_common.hpp"
#include "inspect3d/core/ply.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, size_t size) {
  using namespace inspect3d;
  const auto path = fuzz::write_scratch("input.ply", data, size);
  fuzz::ignoring_input_errors(path, [&] {
    const PlyContents ply = read_ply(path);
    fuzz::check_cloud(ply.cloud);
    fuzz::check_triangles(ply.triangles, ply.cloud.size());
  });
  return 0;
}
