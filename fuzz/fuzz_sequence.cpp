// A pattern sequence file as `patterns --sequence file.json` reads it (apps/inspect3d/
// sequence_arg.cpp): JSON, the "sequence" member or the whole document, sequence_from_json, the
// CLI's projector size when none is given, make_frames. Every frame is evaluated at a few
// coordinates (UBSan checks the formulas), and sequence and frames must survive their own JSON.
#include <algorithm>
#include <nlohmann/json.hpp>

#include "fuzz_common.hpp"
#include "inspect3d/core/json_util.hpp"
#include "inspect3d/core/pattern.hpp"

namespace {

using namespace inspect3d;

void check_frames(const SequenceSpec& s, const std::vector<FrameSpec>& frames) {
  for (const FrameSpec& f : frames) {
    const int extent = f.axis == Axis::X ? s.projector_width : s.projector_height;
    for (int u = 0; u < std::min(extent, 64); ++u) (void)f.value(u);
    (void)f.value(extent - 1);
    try {
      if (!same_formula(frame_from_json(frame_to_json(f), "round trip"), f))
        fuzz::broken_promise("frame_to_json -> frame_from_json changes frame '" + f.role + "'");
    } catch (const InputError& e) {
      fuzz::broken_promise(std::string("frame_from_json rejects frame_to_json: ") + e.what());
    }
  }
}

void check_round_trip(const SequenceSpec& s) {
  const nlohmann::json written = sequence_to_json(s);
  try {
    if (sequence_to_json(sequence_from_json(written, "round trip")) != written)
      fuzz::broken_promise("sequence_to_json -> sequence_from_json changes the sequence");
  } catch (const InputError& e) {
    fuzz::broken_promise(std::string("sequence_from_json rejects sequence_to_json: ") + e.what());
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, size_t size) {
  const auto path = fuzz::write_scratch("sequence.json", data, size);
  fuzz::ignoring_input_errors(path, [&] {
    const nlohmann::json j = json_util::load_file(path);
    SequenceSpec s = sequence_from_json(j.contains("sequence") ? j.at("sequence") : j, "fuzz");
    if (s.projector_width == 0) s.projector_width = 640;  // the default rig's projector
    if (s.projector_height == 0) s.projector_height = 480;
    const std::vector<FrameSpec> frames = make_frames(s);
    check_frames(s, frames);
    check_round_trip(s);
  });
  return 0;
}
