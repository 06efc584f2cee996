// read_npy (image_io.hpp) on arbitrary bytes: header, shape and data size.
#include "fuzz_common.hpp"
#include "inspect3d/core/image_io.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, size_t size) {
  using namespace inspect3d;
  const auto path = fuzz::write_scratch("input.npy", data, size);
  fuzz::ignoring_input_errors(path, [&] {
    const NpyArray a = read_npy(path);
    if (fuzz::checked_product(a.shape, "npy shape") != a.data.size())
      fuzz::broken_promise("npy shape product != " + std::to_string(a.data.size()) + " values");
  });
  return 0;
}
