// read_pcd (pcd.hpp) on arbitrary bytes: header, ASCII, binary and binary_compressed (LZF) data.
#include "fuzz_common.hpp"
#include "inspect3d/core/pcd.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, size_t size) {
  using namespace inspect3d;
  const auto path = fuzz::write_scratch("input.pcd", data, size);
  fuzz::ignoring_input_errors(path, [&] { fuzz::check_cloud(read_pcd(path)); });
  return 0;
}
