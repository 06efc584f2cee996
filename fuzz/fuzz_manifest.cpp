// load_manifest (capture.hpp) on arbitrary bytes as manifest.json: JSON, rig, sequence (its
// frames must equal make_frames), cameras and ground truth. Frame images are not read. A manifest
// that loads must load again from its own manifest_to_json with the same content.
#include <nlohmann/json.hpp>

#include "fuzz_common.hpp"
#include "inspect3d/core/capture.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, size_t size) {
  using namespace inspect3d;
  const auto path = fuzz::write_scratch("manifest.json", data, size);
  fuzz::ignoring_input_errors(path, [&] {
    const CaptureManifest m = load_manifest(path.parent_path());
    const nlohmann::json written = manifest_to_json(m);
    try {
      if (manifest_to_json(manifest_from_json(written, "round trip")) != written)
        fuzz::broken_promise("manifest_to_json -> manifest_from_json changes the manifest");
    } catch (const InputError& e) {
      fuzz::broken_promise(std::string("manifest_from_json rejects manifest_to_json: ") + e.what());
    }
  });
  return 0;
}
