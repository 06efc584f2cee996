#pragma once
// Projected pattern sequences. Every frame is described by a closed-form formula (FrameSpec), so
// a capture's manifest fully defines what was projected and decoding never needs the projector
// images. The formulas are written out in docs/capture-format.md, section "Patterns".
//
// Coordinates: a projector pixel (up, vp) has its centre at integer values; the "coded coordinate"
// u of a frame is up for Axis::X (vertical stripes, code varies along columns) and vp for Axis::Y.
// Values are in [0, 1] (0 = black, 1 = white).
#include <nlohmann/json_fwd.hpp>
#include <string>
#include <vector>

#include "inspect3d/core/image.hpp"

namespace inspect3d {

enum class Axis { X, Y };

struct FrameSpec {
  enum class Kind {
    Constant,      ///< value = level
    Sinusoid,      ///< value = 0.5 + 0.5 * cos(2*pi*u/period_px - phase_rad)
    GrayBit,       ///< value = bit `bit` of gray(floor(u / stripe_px)), 1 = white; with
                   ///< offset_px != 0 see offset_px
    BinaryStrips,  ///< value = 1 where floor((u - shift_px) / width_px) is even, else 0
    Lines,         ///< value = 1 where (u - shift_px) mod period_px < width_px, else 0
  };
  Kind kind = Kind::Constant;
  Axis axis = Axis::X;
  bool inverted = false;   ///< value -> 1 - value (negative / complement frame)
  double level = 1.0;      ///< Constant
  double period_px = 0.0;  ///< Sinusoid, Lines
  double phase_rad = 0.0;  ///< Sinusoid
  int bit = 0;             ///< GrayBit: 0 = least significant
  double stripe_px = 1.0;  ///< GrayBit: width of one code word in projector pixels
  /// GrayBit: shift of the code word edges, projector px. 0 = the sampled formula above (edges of
  /// an integer stripe at c stripe_px - 0.5). Otherwise word c covers the continuous interval
  /// [c stripe_px - 0.5 + offset_px, (c + 1) stripe_px - 0.5 + offset_px) (words < 0 black) and
  /// a pixel's value is the lit fraction of its footprint [u - 0.5, u + 0.5] (box filter), so an
  /// edge can sit between pixel borders (docs/capture-format.md §2.1).
  double offset_px = 0.0;
  double width_px = 0.0;  ///< BinaryStrips, Lines
  double shift_px = 0.0;  ///< BinaryStrips, Lines
  std::string role;       ///< free text describing the frame, e.g. "ps x p32 k0"

  /// Value at coded coordinate u (projector pixel centre coordinate along `axis`).
  [[nodiscard]] double value(double u) const;
  /// Value of projector pixel (x, y).
  [[nodiscard]] double value_at(int x, int y) const { return value(axis == Axis::X ? x : y); }
};

/// Renders one frame at projector resolution; bits > 0 quantizes to 2^bits - 1 levels.
[[nodiscard]] ImageF render_frame(const FrameSpec& f, int width, int height, int bits);

/// Which pattern family a capture uses and its parameters. One flat struct: each family reads
/// the fields listed for it (docs/capture-format.md, "Pattern families"); the others are ignored.
/// Ranges (core/limits.hpp), checked by make_frames() and sequence_from_json() before any frame
/// is made: projector sides <= 32768 px and <= 2^28 px in all, 1 or 2 distinct axes, steps
/// 3..256, at most 16 periods, periods_px and stripe_px finite and >= 2^-15 px, gray_bits 0..30,
/// strip_width_px and line_period_px 2..256, at most 4096 frames in all.
struct SequenceSpec {
  std::string family = "gray_phase";  ///< phase_shift | multi_frequency | gray_code | gray_phase |
                                      ///< strip_edge | line_shift | stereo_phase
  int projector_width = 0;            ///< px; frames are defined over this grid (0 = from rig)
  int projector_height = 0;
  std::vector<Axis> axes{Axis::X};  ///< coded axes, in frame order
  // Phase families.
  int steps = 4;                         ///< N of N-step phase shifting (>= 3)
  std::vector<double> periods_px{32.0};  ///< fringe periods; multi_frequency: finest first
  std::string unwrap = "hierarchical";   ///< multi_frequency: hierarchical | heterodyne
  // Gray-code families.
  int gray_bits = 0;        ///< 0 = as many as the coded extent needs
  double stripe_px = 1.0;   ///< width of the finest Gray code word (gray_phase: the period)
  bool complements = true;  ///< project the inverse of every Gray frame
  bool references = true;   ///< project an all-white and an all-black frame first
  // gray_phase with neither complements nor references: the Gray bits are thresholded at the
  // mean of the phase frames (A of the N-step fit, as SLMaster does).
  /// gray_phase: Gray code edges at c p - 0.5 + gray_offset_px (p = the period; the phase wraps at
  /// c p). Default 0 = edges half a pixel before the wrap; 0.5 = on the wrap (Zhang2012's layout).
  /// Range [-p/2, p/2]; the other families ignore it and need 0.
  double gray_offset_px = 0.0;
  /// gray_phase: complementary Gray code (Zhang2012): one extra Gray bit of stripe p / 2 after the
  /// ordinary bits, decoded with the two-order rule instead of the weak-bit order correction.
  bool complementary_gray = false;
  // Strip-edge and line shifting.
  int strip_width_px = 8;  ///< strip_edge: strip width m (shifted m-1 times)
  int line_period_px = 6;  ///< line_shift: line period
  int line_width_px = 1;   ///< line_shift: lit width of a line
};

/// Number of Gray-code bits used for axis `a` (spec.gray_bits, or what the extent needs).
[[nodiscard]] int gray_bit_count(const SequenceSpec& spec, Axis a);

/// The frames of a sequence, in projection order. InputError "sequence.<field>: ..." when a field
/// is outside its range (see SequenceSpec) or the sequence would exceed kMaxSequenceFrames.
[[nodiscard]] std::vector<FrameSpec> make_frames(const SequenceSpec& spec);

/// JSON (de)serialization; `where` names the source for error messages. sequence_from_json checks
/// every field's range (projector sizes may be 0: taken from the rig later); frame_from_json
/// needs bit in 0..29 and positive widths and periods.
[[nodiscard]] nlohmann::json frame_to_json(const FrameSpec& f);
[[nodiscard]] FrameSpec frame_from_json(const nlohmann::json& j, const std::string& where);
[[nodiscard]] nlohmann::json sequence_to_json(const SequenceSpec& s);
[[nodiscard]] SequenceSpec sequence_from_json(const nlohmann::json& j, const std::string& where);

/// Sinusoid phases that differ by less than this modulo 2 pi are the same (rad).
inline constexpr double kPhaseToleranceRad = 1e-4;

/// True when two frame formulas are the same (used to reject captures whose frames do not belong
/// to the sequence their manifest names). Roles are ignored; sinusoid phases are compared modulo
/// 2 pi within kPhaseToleranceRad, other numbers to a relative 1e-9.
[[nodiscard]] bool same_formula(const FrameSpec& a, const FrameSpec& b);

}  // namespace inspect3d
