#include <cmath>
#include <nlohmann/json.hpp>
#include <numbers>

#include "inspect3d/core/error.hpp"
#include "inspect3d/core/json_util.hpp"
#include "inspect3d/core/limits.hpp"
#include "inspect3d/core/pattern.hpp"
#include "pattern_internal.hpp"

namespace inspect3d {

using nlohmann::json;
namespace ju = json_util;

namespace {

const char* kind_name(FrameSpec::Kind k) {
  switch (k) {
    case FrameSpec::Kind::Constant:
      return "constant";
    case FrameSpec::Kind::Sinusoid:
      return "sinusoid";
    case FrameSpec::Kind::GrayBit:
      return "gray_bit";
    case FrameSpec::Kind::BinaryStrips:
      return "binary_strips";
    case FrameSpec::Kind::Lines:
      return "lines";
  }
  return "?";
}

Axis axis_from(const json& j, const std::string& where, const std::string& path) {
  const std::string a = ju::string(j, where, path);
  if (a == "x") return Axis::X;
  if (a == "y") return Axis::Y;
  throw input_error(where, path, "axis must be \"x\" or \"y\", got \"" + a + "\"");
}

}  // namespace

json frame_to_json(const FrameSpec& f) {
  json j = {{"kind", kind_name(f.kind)}, {"role", f.role}};
  if (f.inverted) j["inverted"] = true;
  switch (f.kind) {
    case FrameSpec::Kind::Constant:
      j["level"] = f.level;
      return j;
    case FrameSpec::Kind::Sinusoid:
      j["period_px"] = f.period_px;
      j["phase_rad"] = f.phase_rad;
      break;
    case FrameSpec::Kind::GrayBit:
      j["bit"] = f.bit;
      j["stripe_px"] = f.stripe_px;
      if (f.offset_px != 0.0) j["offset_px"] = f.offset_px;  // absent = 0 (older manifests)
      break;
    case FrameSpec::Kind::BinaryStrips:
      j["width_px"] = f.width_px;
      j["shift_px"] = f.shift_px;
      break;
    case FrameSpec::Kind::Lines:
      j["period_px"] = f.period_px;
      j["width_px"] = f.width_px;
      j["shift_px"] = f.shift_px;
      break;
  }
  j["axis"] = f.axis == Axis::X ? "x" : "y";
  return j;
}

FrameSpec frame_from_json(const json& j, const std::string& where) {
  FrameSpec f;
  const std::string kind = ju::string(ju::member(j, "kind", where, ""), where, "kind");
  f.role = ju::string_or(j, "role", "", where, "");
  f.inverted = ju::boolean_or(j, "inverted", false, where, "");
  auto num = [&](const char* key) {
    return ju::finite_number(ju::member(j, key, where, ""), where, key);
  };
  auto positive = [&](const char* key) {  // widths and periods divide the coordinate
    const double v = num(key);
    if (!(v > 0)) throw input_error(where, key, "must be > 0, got " + std::to_string(v));
    return v;
  };
  if (kind == "constant") {
    f.kind = FrameSpec::Kind::Constant;
    f.level = num("level");
    return f;
  }
  f.axis = axis_from(ju::member(j, "axis", where, ""), where, "axis");
  if (kind == "sinusoid") {
    f.kind = FrameSpec::Kind::Sinusoid;
    f.period_px = positive("period_px");
    f.phase_rad = num("phase_rad");
  } else if (kind == "gray_bit") {
    f.kind = FrameSpec::Kind::GrayBit;
    f.bit = ju::integer(ju::member(j, "bit", where, ""), where, "bit");
    if (f.bit < 0 || f.bit >= limits::kMaxGrayBits)
      throw input_error(
          where, "bit",
          std::to_string(f.bit) + " is outside 0.." + std::to_string(limits::kMaxGrayBits - 1));
    f.stripe_px = positive("stripe_px");
    if (j.contains("offset_px")) f.offset_px = num("offset_px");
  } else if (kind == "binary_strips") {
    f.kind = FrameSpec::Kind::BinaryStrips;
    f.width_px = positive("width_px");
    f.shift_px = num("shift_px");
  } else if (kind == "lines") {
    f.kind = FrameSpec::Kind::Lines;
    f.period_px = positive("period_px");
    f.width_px = positive("width_px");
    f.shift_px = num("shift_px");
  } else {
    throw input_error(where, "kind", "unknown frame kind \"" + kind + "\"");
  }
  return f;
}

json sequence_to_json(const SequenceSpec& s) {
  json axes = json::array();
  for (Axis a : s.axes) axes.push_back(a == Axis::X ? "x" : "y");
  json j = {{"family", s.family},
            {"projector_width", s.projector_width},
            {"projector_height", s.projector_height},
            {"axes", axes},
            {"steps", s.steps},
            {"periods_px", s.periods_px},
            {"unwrap", s.unwrap},
            {"gray_bits", s.gray_bits},
            {"stripe_px", s.stripe_px},
            {"complements", s.complements},
            {"references", s.references},
            {"strip_width_px", s.strip_width_px},
            {"line_period_px", s.line_period_px},
            {"line_width_px", s.line_width_px}};
  // Written only when set, so manifests of the other sequences stay as they were.
  if (s.gray_offset_px != 0.0) j["gray_offset_px"] = s.gray_offset_px;
  if (s.complementary_gray) j["complementary_gray"] = true;
  return j;
}

SequenceSpec sequence_from_json(const json& j, const std::string& where) {
  if (!j.is_object()) throw input_error(where, "sequence", "expected an object");
  SequenceSpec s;
  const std::string p = "sequence";
  s.family = ju::string(ju::member(j, "family", where, p), where, p + ".family");
  s.projector_width = ju::integer_or(j, "projector_width", s.projector_width, where, p);
  s.projector_height = ju::integer_or(j, "projector_height", s.projector_height, where, p);
  if (auto it = j.find("axes"); it != j.end()) {
    if (!it->is_array() || it->empty())
      throw input_error(where, p + ".axes", "expected [\"x\"] and/or [\"y\"]");
    s.axes.clear();
    for (size_t i = 0; i < it->size(); ++i)
      s.axes.push_back(axis_from((*it)[i], where, p + ".axes[" + std::to_string(i) + "]"));
  }
  s.steps = ju::integer_or(j, "steps", s.steps, where, p);
  if (auto it = j.find("periods_px"); it != j.end()) {
    if (!it->is_array() || it->empty())
      throw input_error(where, p + ".periods_px", "expected a list of numbers");
    s.periods_px.clear();
    for (size_t i = 0; i < it->size(); ++i)
      s.periods_px.push_back(
          ju::finite_number((*it)[i], where, p + ".periods_px[" + std::to_string(i) + "]"));
  }
  s.unwrap = ju::string_or(j, "unwrap", s.unwrap, where, p);
  s.gray_bits = ju::integer_or(j, "gray_bits", s.gray_bits, where, p);
  s.stripe_px = ju::number_or(j, "stripe_px", s.stripe_px, where, p);
  s.complements = ju::boolean_or(j, "complements", s.complements, where, p);
  s.references = ju::boolean_or(j, "references", s.references, where, p);
  s.gray_offset_px = ju::number_or(j, "gray_offset_px", s.gray_offset_px, where, p);
  s.complementary_gray = ju::boolean_or(j, "complementary_gray", s.complementary_gray, where, p);
  s.strip_width_px = ju::integer_or(j, "strip_width_px", s.strip_width_px, where, p);
  s.line_period_px = ju::integer_or(j, "line_period_px", s.line_period_px, where, p);
  s.line_width_px = ju::integer_or(j, "line_width_px", s.line_width_px, where, p);
  try {  // ranges of core/limits.hpp, before anything is sized by these fields
    check_sequence_fields(s);
  } catch (const InputError& e) {
    throw input_error(where, "", e.what());
  }
  return s;
}

bool same_formula(const FrameSpec& a, const FrameSpec& b) {
  // Roles are descriptive only; compare the formula's fields (1e-9 absorbs JSON round trips).
  auto eq = [](double x, double y) { return std::abs(x - y) <= 1e-9 * (1.0 + std::abs(x)); };
  // Phases are the same modulo 2 pi, within kPhaseToleranceRad (other systems write 2 pi / 3 as
  // 2.0944 or 8.37758; phase steps are >= 2 pi / 64 = 0.098 rad apart).
  auto same_phase = [](double x, double y) {
    const double d = std::remainder(x - y, 2.0 * std::numbers::pi);
    return std::abs(d) <= kPhaseToleranceRad;
  };
  if (a.kind != b.kind || a.inverted != b.inverted) return false;
  if (a.kind == FrameSpec::Kind::Constant) return eq(a.level, b.level);
  if (a.axis != b.axis) return false;
  switch (a.kind) {
    case FrameSpec::Kind::Sinusoid:
      return eq(a.period_px, b.period_px) && same_phase(a.phase_rad, b.phase_rad);
    case FrameSpec::Kind::GrayBit:
      return a.bit == b.bit && eq(a.stripe_px, b.stripe_px) &&
             std::abs(a.offset_px - b.offset_px) <= 1e-9 * (1.0 + a.stripe_px);
    case FrameSpec::Kind::BinaryStrips:
      return eq(a.width_px, b.width_px) && eq(a.shift_px, b.shift_px);
    case FrameSpec::Kind::Lines:
      return eq(a.period_px, b.period_px) && eq(a.width_px, b.width_px) &&
             eq(a.shift_px, b.shift_px);
    default:
      return true;
  }
}

}  // namespace inspect3d
