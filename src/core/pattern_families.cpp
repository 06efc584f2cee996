// Frame generation for each pattern family (docs/capture-format.md, "Pattern families").
#include <cmath>

#include "inspect3d/core/error.hpp"
#include "inspect3d/core/limits.hpp"
#include "inspect3d/core/pattern.hpp"
#include "pattern_internal.hpp"

namespace inspect3d {

namespace {

constexpr double kTwoPi = 6.283185307179586476925;

int coded_extent(const SequenceSpec& s, Axis a) {
  return a == Axis::X ? s.projector_width : s.projector_height;
}

const char* axis_name(Axis a) { return a == Axis::X ? "x" : "y"; }

FrameSpec constant(double level, const std::string& role) {
  FrameSpec f;
  f.kind = FrameSpec::Kind::Constant;
  f.level = level;
  f.role = role;
  return f;
}

void add_references(const SequenceSpec& s, std::vector<FrameSpec>& out) {
  if (!s.references) return;
  out.push_back(constant(1.0, "white"));
  out.push_back(constant(0.0, "black"));
}

void add_phase_steps(Axis a, int steps, double period, std::vector<FrameSpec>& out) {
  for (int k = 0; k < steps; ++k) {
    FrameSpec f;
    f.kind = FrameSpec::Kind::Sinusoid;
    f.axis = a;
    f.period_px = period;
    f.phase_rad = kTwoPi * k / steps;
    f.role = std::string("ps ") + axis_name(a) + " p" + std::to_string(period) + " k" +
             std::to_string(k);
    out.push_back(f);
  }
}

}  // namespace

int gray_bit_count(const SequenceSpec& s, Axis a) {
  if (s.gray_bits > 0) return s.gray_bits;
  const double words = std::ceil(coded_extent(s, a) / s.stripe_px);
  // Bounded before the conversion to int: a stripe of 1e-320 px would be an out-of-range cast.
  // Validated specs (extent <= 2^15 px, stripe >= 2^-15 px) need at most 2^30 words anyway.
  if (!(words > 1)) return 1;
  return static_cast<int>(std::min<double>(std::ceil(std::log2(words)), limits::kMaxGrayBits));
}

namespace {

void push_gray(const SequenceSpec& s, FrameSpec f, std::vector<FrameSpec>& out) {
  out.push_back(f);
  if (!s.complements) return;
  f.inverted = true;
  f.role += " inv";
  out.push_back(f);
}

/// Gray frames MSB -> LSB with edges shifted by `offset_px` (0 outside gray_phase); with
/// `complementary`, then the extra bit of the complementary Gray code (Zhang2012): bit 0 of the
/// code of stripe w / 2, whose edges fall at the middles of the ordinary words.
void add_gray_bits(const SequenceSpec& s, Axis a, double offset_px, bool complementary,
                   std::vector<FrameSpec>& out) {
  const int bits = gray_bit_count(s, a);
  for (int b = bits - 1; b >= 0; --b) {
    FrameSpec f;
    f.kind = FrameSpec::Kind::GrayBit;
    f.axis = a;
    f.bit = b;
    f.stripe_px = s.stripe_px;
    f.offset_px = offset_px;
    f.role = std::string("gray ") + axis_name(a) + " bit" + std::to_string(b);
    push_gray(s, f, out);
  }
  if (!complementary) return;
  FrameSpec f;
  f.kind = FrameSpec::Kind::GrayBit;
  f.axis = a;
  f.bit = 0;
  f.stripe_px = 0.5 * s.stripe_px;
  f.offset_px = offset_px;
  f.role = std::string("gray ") + axis_name(a) + " cgc";
  push_gray(s, f, out);
}

void check_frame_count(const std::vector<FrameSpec>& frames) {
  if (frames.size() > static_cast<size_t>(limits::kMaxSequenceFrames))
    throw InputError(
        "sequence: " + std::to_string(frames.size()) + " frames, more than the limit of " +
        std::to_string(limits::kMaxSequenceFrames) + " (fewer steps, periods, bits or axes)");
}

}  // namespace

std::vector<FrameSpec> make_frames(const SequenceSpec& s) {
  check_sequence_fields(s);
  check_sequence_size(s);
  std::vector<FrameSpec> out;
  const std::string& fam = s.family;
  if (fam == "phase_shift" || fam == "stereo_phase") {
    if (s.periods_px.size() != 1)
      throw InputError("sequence.periods_px: " + fam + " needs one period");
    for (Axis a : s.axes) add_phase_steps(a, s.steps, s.periods_px[0], out);
  } else if (fam == "multi_frequency") {
    if (s.periods_px.size() < 2)
      throw InputError("sequence.periods_px: multi_frequency needs at least two periods");
    for (Axis a : s.axes)
      for (double p : s.periods_px) add_phase_steps(a, s.steps, p, out);
  } else if (fam == "gray_code") {
    add_references(s, out);
    for (Axis a : s.axes) add_gray_bits(s, a, 0.0, false, out);
  } else if (fam == "gray_phase") {
    if (s.periods_px.size() != 1)
      throw InputError("sequence.periods_px: gray_phase needs one period");
    SequenceSpec g = s;
    g.stripe_px = s.periods_px[0];  // one Gray code word per fringe period
    add_references(s, out);
    for (Axis a : s.axes) {
      add_gray_bits(g, a, s.gray_offset_px, s.complementary_gray, out);
      add_phase_steps(a, s.steps, s.periods_px[0], out);
    }
  } else if (fam == "strip_edge" || fam == "line_shift") {
    append_edge_family_frames(s, out);
  } else {
    throw InputError("sequence.family: unknown pattern family '" + fam + "'");
  }
  check_frame_count(out);
  return out;
}

}  // namespace inspect3d
