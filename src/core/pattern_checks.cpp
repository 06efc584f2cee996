// Validation of SequenceSpec fields against the ranges of core/limits.hpp, before any frame is
// generated: a sequence file of a few bytes must not ask for billions of frames, shifts wider
// than a 64-bit code or float-to-int conversions out of range.
#include <cmath>
#include <cstdint>
#include <string>

#include "core/io_detail.hpp"
#include "inspect3d/core/error.hpp"
#include "inspect3d/core/limits.hpp"
#include "pattern_internal.hpp"

namespace inspect3d {

namespace {

[[noreturn]] void fail(const std::string& field, const std::string& what) {
  throw InputError("sequence." + field + ": " + what);
}

void check_range(long long v, long long lo, long long hi, const std::string& field) {
  if (v < lo || v > hi)
    fail(field,
         std::to_string(v) + " is outside " + std::to_string(lo) + ".." + std::to_string(hi));
}

/// Shortest text of v that reads back exactly (std::to_string prints 1e-320 as 0.000000).
std::string number_text(double v) {
  std::string out;
  io_detail::append_number(out, v);
  return out;
}

/// A width in projector px that Gray code words or fringes may have: finite and at least
/// kMinStripePx, so that the word count of any extent within the limits fits kMaxGrayBits bits.
void check_width_px(double v, const std::string& field) {
  if (!std::isfinite(v) || !(v >= limits::kMinStripePx))
    fail(field,
         number_text(v) + " must be finite and >= " + number_text(limits::kMinStripePx) + " px");
}

void check_family(const std::string& fam) {
  for (const char* known : {"phase_shift", "multi_frequency", "gray_code", "gray_phase",
                            "strip_edge", "line_shift", "stereo_phase"})
    if (fam == known) return;
  fail("family", "unknown pattern family '" + fam +
                     "' (phase_shift, multi_frequency, gray_code, gray_phase, strip_edge, "
                     "line_shift, stereo_phase)");
}

void check_axes(const SequenceSpec& s) {
  if (s.axes.empty() || s.axes.size() > 2) fail("axes", "need one or two axes (x and/or y)");
  if (s.axes.size() == 2 && s.axes[0] == s.axes[1]) fail("axes", "an axis is listed twice");
}

void check_edge_fields(const SequenceSpec& s) {
  if (s.family == "strip_edge")
    check_range(s.strip_width_px, 2, limits::kMaxShiftPeriodPx, "strip_width_px");
  if (s.family != "line_shift") return;
  check_range(s.line_period_px, 2, limits::kMaxShiftPeriodPx, "line_period_px");
  if (s.line_width_px < 1 || s.line_width_px > s.line_period_px / 2)  // 2 * w could overflow
    fail("line_width_px",
         "must be in [1, line_period_px / 2], got " + std::to_string(s.line_width_px));
}

/// gray_offset_px within [-p/2, p/2] of the gray_phase period (0 elsewhere: no other family reads
/// it, and a silently ignored offset would shift a user's coordinates); complementary_gray only
/// for gray_phase, whose extra bit (stripe p / 2) must keep the stripe limit and the bit count.
void check_gray_phase_fields(const SequenceSpec& s) {
  const bool gp = s.family == "gray_phase";
  if (!std::isfinite(s.gray_offset_px))
    fail("gray_offset_px", number_text(s.gray_offset_px) + " must be finite");
  if (!gp && s.gray_offset_px != 0.0)
    fail("gray_offset_px", "only gray_phase reads it (family " + s.family + "), must be 0");
  if (!gp && s.complementary_gray)
    fail("complementary_gray",
         "only gray_phase has a complementary Gray code (family " + s.family + ")");
  if (!gp || s.periods_px.empty()) return;
  const double p = s.periods_px[0];
  if (std::abs(s.gray_offset_px) > 0.5 * p)
    fail("gray_offset_px", number_text(s.gray_offset_px) + " is outside [-p/2, p/2] for period " +
                               number_text(p) + " px");
  if (s.complementary_gray && !(0.5 * p >= limits::kMinStripePx))
    fail("complementary_gray", "half the period " + number_text(p) + " px is below " +
                                   number_text(limits::kMinStripePx) + " px");
  if (s.complementary_gray && s.gray_bits >= limits::kMaxGrayBits)
    fail("complementary_gray", "gray_bits " + std::to_string(s.gray_bits) +
                                   " leaves no room for the extra bit (at most " +
                                   std::to_string(limits::kMaxGrayBits) + " in all)");
}

}  // namespace

void check_sequence_fields(const SequenceSpec& s) {
  check_family(s.family);
  // 0 = not set yet (taken from the rig's projector); set sizes must be within the limits.
  check_range(s.projector_width, 0, limits::kMaxImageSide, "projector_width");
  check_range(s.projector_height, 0, limits::kMaxImageSide, "projector_height");
  check_axes(s);
  check_range(s.steps, 3, limits::kMaxPhaseSteps, "steps");
  if (s.periods_px.size() > static_cast<size_t>(limits::kMaxPeriods))
    fail("periods_px", std::to_string(s.periods_px.size()) + " periods, at most " +
                           std::to_string(limits::kMaxPeriods));
  for (size_t i = 0; i < s.periods_px.size(); ++i)
    check_width_px(s.periods_px[i], "periods_px[" + std::to_string(i) + "]");
  check_range(s.gray_bits, 0, limits::kMaxGrayBits, "gray_bits");
  check_width_px(s.stripe_px, "stripe_px");
  check_gray_phase_fields(s);
  check_edge_fields(s);
}

void check_sequence_size(const SequenceSpec& s) {
  const std::string size =
      std::to_string(s.projector_width) + " x " + std::to_string(s.projector_height) + " px";
  if (s.projector_width <= 0 || s.projector_height <= 0)
    fail("projector_width/height", size + ": must be > 0");
  // Each side is <= kMaxImageSide (check_sequence_fields), so the product fits in 64 bits.
  if (std::int64_t{s.projector_width} * s.projector_height > limits::kMaxImagePixels)
    fail("projector_width/height",
         size + " exceeds the limit of " + std::to_string(limits::kMaxImagePixels) + " pixels");
}

}  // namespace inspect3d
