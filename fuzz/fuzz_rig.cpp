// load_rig (rig.hpp) on arbitrary bytes: JSON parsing, then rig validation. A rig that loads must
// keep rig.hpp's promises (1-4 cameras, sizes > 0, a usable sensor bit depth) and must load again
// from its own rig_to_json (what `simulate` writes into a manifest) with the same content.
#include <nlohmann/json.hpp>

#include "fuzz_common.hpp"
#include "inspect3d/core/rig.hpp"

namespace {

void check_rig(const inspect3d::Rig& rig) {
  namespace fz = inspect3d::fuzz;
  if (rig.cameras.empty() || rig.cameras.size() > 4)
    fz::broken_promise("rig with " + std::to_string(rig.cameras.size()) + " cameras");
  for (const auto& cam : rig.cameras) {
    if (cam.device.model.width <= 0 || cam.device.model.height <= 0)
      fz::broken_promise("camera '" + cam.name + "' size not > 0");
    (void)cam.sensor.dn_max();  // 1 << bits: UBSan reports a bit depth the reader let through
  }
  const auto& proj = rig.projector.device.model;
  if (proj.width <= 0 || proj.height <= 0) fz::broken_promise("projector size not > 0");
  const nlohmann::json written = inspect3d::rig_to_json(rig);
  try {
    if (inspect3d::rig_to_json(inspect3d::rig_from_json(written, "round trip")) != written)
      fz::broken_promise("rig_to_json -> rig_from_json changes the rig");
  } catch (const inspect3d::InputError& e) {
    fz::broken_promise(std::string("rig_from_json rejects rig_to_json's output: ") + e.what());
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, size_t size) {
  using namespace inspect3d;
  const auto path = fuzz::write_scratch("rig.json", data, size);
  fuzz::ignoring_input_errors(path, [&] { check_rig(load_rig(path)); });
  return 0;
}
