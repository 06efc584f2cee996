#pragma once
// Where each kind of frame sits in a sequence's canonical frame list. Decoders find their frames
// by formula (kind, axis, bit, period, shift), never by position, so they follow make_frames().
#include <vector>

#include "inspect3d/core/pattern.hpp"

namespace inspect3d::sl::detail {

struct PhaseSet {
  double period_px = 0.0;
  std::vector<int> frames;         ///< frame index of each step
  std::vector<double> shifts_rad;  ///< delta_k of each step
};

struct GraySet {
  double stripe_px = 1.0;
  std::vector<int> pos;    ///< frame index per bit, LSB first
  std::vector<int> neg;    ///< inverse frame per bit (empty without complements)
  int words = 0;           ///< code words inside the coded extent: ceil(extent / stripe_px)
  double offset_px = 0.0;  ///< edges at c stripe_px - 0.5 + offset_px (FrameSpec::offset_px)
  /// Complementary Gray code (Zhang2012): frame of the extra bit (stripe_px / 2) and its inverse;
  /// -1 when the sequence has none.
  int extra_pos = -1;
  int extra_neg = -1;
  [[nodiscard]] bool complementary() const { return extra_pos >= 0; }
  [[nodiscard]] int bits() const { return static_cast<int>(pos.size()); }
};

struct StripSet {
  int width_px = 0;
  std::vector<int> pos, neg;  ///< per shift 0..m-1
};

struct LineSet {
  int period_px = 0;
  int width_px = 0;
  std::vector<int> frames;  ///< per shift 0..P-1
};

struct AxisLayout {
  Axis axis = Axis::X;
  int extent = 0;  ///< projector width (X) or height (Y)
  GraySet gray;
  std::vector<PhaseSet> phases;  ///< in sequence order (multi_frequency: finest first)
  StripSet strips;
  LineSet lines;
};

struct FrameLayout {
  int white = -1;
  int black = -1;
  std::vector<AxisLayout> axes;  ///< in spec.axes order
};

/// Throws InputError when the frames are not a complete, consistent set for their families.
[[nodiscard]] FrameLayout layout_frames(const SequenceSpec& spec,
                                        const std::vector<FrameSpec>& frames);

}  // namespace inspect3d::sl::detail
