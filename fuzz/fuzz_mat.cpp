// read_mat_file (mat_file.hpp) on arbitrary bytes: every variable, then only "xyz" (the path that
// skips other variables without decompressing them). Each array must hold exactly
// product(dims) values of its class.
#include "fuzz_common.hpp"
#include "inspect3d/core/mat_file.hpp"

namespace {

void check_mat(const inspect3d::MatFile& mat) {
  using inspect3d::MatClass;
  namespace fz = inspect3d::fuzz;
  for (const auto& a : mat.arrays) {
    if (a.dims.size() < 2) fz::broken_promise("MAT array '" + a.name + "' with < 2 dims");
    const size_t n = fz::checked_product(a.dims, "MAT array '" + a.name + "'");
    const bool is_double = a.type == MatClass::Double;
    const size_t held = is_double ? a.doubles.size() : a.uint8s.size();
    const size_t other = is_double ? a.uint8s.size() : a.doubles.size();
    if (held != n || other != 0 || a.numel() != n)
      fz::broken_promise("MAT array '" + a.name + "': dims product " + std::to_string(n) +
                         ", values " + std::to_string(held) + " + " + std::to_string(other));
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, size_t size) {
  using namespace inspect3d;
  const auto path = fuzz::write_scratch("input.mat", data, size);
  fuzz::ignoring_input_errors(path, [&] { check_mat(read_mat_file(path)); });
  fuzz::ignoring_input_errors(path, [&] { check_mat(read_mat_file(path, {"xyz"})); });
  return 0;
}
