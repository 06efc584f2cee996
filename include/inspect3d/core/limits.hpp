#pragma once
// Bounds on the sizes and counts that inspect3d reads from files and flags. Every reader and
// validator applies them *before* allocating, so a few bytes of bad input cannot ask for
// gigabytes; values past a bound are InputErrors naming the file, the field and the value.
//
// The bounds are generous for real hardware and far below what would exhaust a workstation:
//   * images (camera and projector sizes in a rig or sequence, frame files): at most
//     kMaxImageSide px per side and kMaxImagePixels px in all. The largest industrial sensors
//     (151 MP, 14204 x 10652) and 8K projectors fit; one float frame of the limit is 1 GiB.
//   * pattern sequences: at most kMaxSequenceFrames frames, each family parameter bounded below.
#include <cstdint>
#include <string>

namespace inspect3d::limits {

/// Largest width or height of an image, camera or projector, px.
inline constexpr int kMaxImageSide = 32768;
/// Largest width x height of an image, camera or projector, px (2^28 = 268 M px).
inline constexpr std::int64_t kMaxImagePixels = std::int64_t{1} << 28;

/// Largest number of frames one pattern sequence may generate.
inline constexpr int kMaxSequenceFrames = 4096;
/// Largest N of N-step phase shifting (`steps`).
inline constexpr int kMaxPhaseSteps = 256;
/// Largest number of fringe periods (`periods_px` entries) of one sequence.
inline constexpr int kMaxPeriods = 16;
/// Largest number of Gray-code bits per axis (`gray_bits`, or what the extent needs): code words
/// must stay exact in the decoders' 32-bit integers.
inline constexpr int kMaxGrayBits = 30;
/// Smallest Gray-code word width, px: kMaxImageSide / 2^kMaxGrayBits, so that no projector
/// extent within the limits needs more than kMaxGrayBits bits.
inline constexpr double kMinStripePx = 1.0 / (1 << (kMaxGrayBits - 15));
/// Largest strip width (strip_edge) and line period (line_shift), px: each shift is a frame.
inline constexpr int kMaxShiftPeriodPx = 256;

/// Checks an image size against kMaxImageSide and kMaxImagePixels (and > 0). InputError naming
/// `where` and `field` ("cameras[0].width/height", ...) with the size and the limit.
void check_image_size(std::int64_t width, std::int64_t height, const std::string& where,
                      const std::string& field);

}  // namespace inspect3d::limits
