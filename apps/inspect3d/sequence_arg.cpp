#include "sequence_arg.hpp"

#include <algorithm>
#include <filesystem>
#include <nlohmann/json.hpp>

#include "inspect3d/core/error.hpp"
#include "inspect3d/core/json_util.hpp"

namespace inspect3d::cli {

SequenceSpec sequence_from_arg(const std::string& arg, int pw, int ph) {
  SequenceSpec s;
  if (arg.size() > 5 && arg.substr(arg.size() - 5) == ".json") {
    const nlohmann::json j = json_util::load_file(arg);
    const nlohmann::json& sj = j.contains("sequence") ? j["sequence"] : j;
    s = sequence_from_json(sj, arg);
  } else {
    s.family = arg;
    if (arg == "phase_shift") {
      // One period over the larger projector side: the only phase_shift sequence that decodes
      // to absolute coordinates on its own (shorter periods need multi_frequency or gray_phase).
      s.steps = 4;
      s.periods_px = {static_cast<double>(std::max(pw, ph))};
    } else if (arg == "multi_frequency") {
      s.steps = 4;
      s.periods_px = {32.0, 256.0, static_cast<double>(std::max(pw, ph))};
    } else if (arg == "stereo_phase") {
      s.steps = 3;  // one high-frequency 3-step sequence, 48 periods across the width
      s.periods_px = {pw / 48.0};
    } else if (arg == "gray_phase") {
      s.steps = 4;
      s.periods_px = {32.0};
    }
  }
  if (s.projector_width == 0) s.projector_width = pw;
  if (s.projector_height == 0) s.projector_height = ph;
  (void)make_frames(s);  // validates the family and its parameters
  return s;
}

}  // namespace inspect3d::cli
