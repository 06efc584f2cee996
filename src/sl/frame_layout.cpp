#include "sl/frame_layout.hpp"

#include <cmath>
#include <string>

#include "inspect3d/core/error.hpp"

namespace inspect3d::sl::detail {

namespace {

void put(std::vector<int>& v, int slot, int frame, const std::string& what) {
  if (slot < 0) throw InputError("sequence: negative " + what + " index");
  if (static_cast<int>(v.size()) <= slot) v.resize(slot + 1, -1);
  v[slot] = frame;
}

void add_phase(AxisLayout& a, const FrameSpec& f, int index) {
  for (auto& set : a.phases)
    if (std::abs(set.period_px - f.period_px) <= 1e-9 * f.period_px) {
      set.frames.push_back(index);
      set.shifts_rad.push_back(f.phase_rad);
      return;
    }
  a.phases.push_back({f.period_px, {index}, {f.phase_rad}});
}

/// `extra`: f is the complementary Gray bit of a gray_phase sequence (is_extra_gray_bit).
void add_frame(AxisLayout& a, const FrameSpec& f, int index, bool extra) {
  const auto slot = static_cast<int>(std::lround(f.shift_px));
  switch (f.kind) {
    case FrameSpec::Kind::Sinusoid:
      add_phase(a, f, index);
      break;
    case FrameSpec::Kind::GrayBit:
      if (extra) {  // the complementary bit, stripe half the others'
        (f.inverted ? a.gray.extra_neg : a.gray.extra_pos) = index;
        break;
      }
      a.gray.stripe_px = f.stripe_px;
      a.gray.offset_px = f.offset_px;
      put(f.inverted ? a.gray.neg : a.gray.pos, f.bit, index, "gray bit");
      break;
    case FrameSpec::Kind::BinaryStrips:
      a.strips.width_px = static_cast<int>(std::lround(f.width_px));
      put(f.inverted ? a.strips.neg : a.strips.pos, slot, index, "strip shift");
      break;
    case FrameSpec::Kind::Lines:
      a.lines.period_px = static_cast<int>(std::lround(f.period_px));
      a.lines.width_px = static_cast<int>(std::lround(f.width_px));
      put(a.lines.frames, slot, index, "line shift");
      break;
    case FrameSpec::Kind::Constant:
      break;
  }
}

/// The complementary Gray code's extra frame: bit 0 with a stripe of half the period.
bool is_extra_gray_bit(const SequenceSpec& spec, const FrameSpec& f) {
  if (f.kind != FrameSpec::Kind::GrayBit || !spec.complementary_gray || f.bit != 0 ||
      spec.periods_px.empty())
    return false;
  const double half = 0.5 * spec.periods_px[0];
  return std::abs(f.stripe_px - half) <= 1e-9 * half;
}

bool complete(const std::vector<int>& v) {
  for (int i : v)
    if (i < 0) return false;
  return true;
}

void check_axis(const AxisLayout& a) {
  const GraySet& g = a.gray;
  if (!complete(g.pos) || (!g.neg.empty() && (g.neg.size() != g.pos.size() || !complete(g.neg))))
    throw InputError("sequence: incomplete Gray code frames");
  if (!complete(a.strips.pos) || a.strips.pos.size() != a.strips.neg.size() ||
      !complete(a.strips.neg))
    throw InputError("sequence: strip frames need a positive and a negative frame per shift");
  if (!complete(a.lines.frames)) throw InputError("sequence: incomplete line frames");
  if ((g.extra_neg >= 0 && g.extra_pos < 0) || (g.extra_pos >= 0 && g.pos.empty()) ||
      (g.extra_pos >= 0 && !g.neg.empty() && g.extra_neg < 0))
    throw InputError("sequence: incomplete complementary Gray code frames");
  for (const auto& p : a.phases)
    if (p.frames.size() < 3) throw InputError("sequence.steps: phase shifting needs N >= 3");
}

}  // namespace

FrameLayout layout_frames(const SequenceSpec& spec, const std::vector<FrameSpec>& frames) {
  FrameLayout out;
  for (Axis ax : spec.axes) {
    AxisLayout a;
    a.axis = ax;
    a.extent = ax == Axis::X ? spec.projector_width : spec.projector_height;
    out.axes.push_back(a);
  }
  for (int i = 0; i < static_cast<int>(frames.size()); ++i) {
    const FrameSpec& f = frames[i];
    if (f.kind == FrameSpec::Kind::Constant) {
      (f.level >= 0.5 ? out.white : out.black) = i;
      continue;
    }
    for (auto& a : out.axes)
      if (a.axis == f.axis) add_frame(a, f, i, is_extra_gray_bit(spec, f));
  }
  for (auto& a : out.axes) {
    check_axis(a);
    a.gray.words = static_cast<int>(std::ceil(a.extent / a.gray.stripe_px - 1e-9));
  }
  return out;
}

}  // namespace inspect3d::sl::detail
