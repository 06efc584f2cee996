#pragma once
// Gray-code decoding (binary-reflected Gray code g = c XOR (c >> 1), core/pattern.hpp).
//
// Bit decision per pixel, bit b with frame I_b:
//   with complements:      d_b = I_b - I_b_inv,                       bit = d_b > 0
//   with references only:  d_b = 2 (I_b - (I_white + I_black) / 2),  bit = d_b > 0
// (the factor 2 puts both on the same scale, so one threshold serves both). A bit is weak when
// |d_b| < gray_min_diff_dn. Gray -> binary: c = g XOR (g >> 1) XOR (g >> 2) ...
// Decoded coordinate of code word c with stripe width w: (c + 0.5) w - 0.5, the centre of the
// word's projector pixels [c w, (c + 1) w - 1] in the pixel-centre convention (for w = 1: c).
//
// Order correction (gray_phase, line_shift): a fine code (phase, line shift) gives the position t
// of the pixel inside its word, t in [0, w) from the word's lower boundary at c w - 0.5. Near a
// boundary the Gray word can be misread by one (blur, noise), and only one bit changes across a
// boundary: the one separating words k-1 and k is bit ctz(k). When t < w/4 (just past a lower
// boundary) the alternative is word c+1 (misread across c|c+1, bit ctz(c+1)); when t > 3w/4 it is
// c-1 (bit ctz(c)). The alternative wins when its separating bit is weak
// (|d| < weak_ratio * max_b |d_b|) and weaker than the bit of the other boundary: a correctly read
// pixel near its own lower boundary has a weak ctz(c) and a strong ctz(c+1), a misread one the
// reverse, so the comparison decides without thresholds on absolute levels. This replaces the
// plain "closest to the Gray-decoded coordinate" rule, which cannot tell a misread word from a
// correct one at a boundary (both lie half a word from the word centre).
#include <cstdint>
#include <limits>
#include <vector>

namespace inspect3d::sl {

constexpr int kMaxGrayBits = 24;

/// Row pointers of one coded axis' Gray frames (LSB first).
struct GrayRows {
  int bits = 0;
  const float* pos[kMaxGrayBits] = {};
  const float* neg[kMaxGrayBits] = {};  ///< null without complements
  const float* threshold = nullptr;     ///< (white + black) / 2 row without complements

  [[nodiscard]] float diff(int bit, int x) const {
    return neg[bit] != nullptr ? pos[bit][x] - neg[bit][x] : 2.0f * (pos[bit][x] - threshold[x]);
  }
};

/// Binary code from Gray code.
[[nodiscard]] inline std::uint32_t gray_to_binary(std::uint32_t g) {
  g ^= g >> 1;
  g ^= g >> 2;
  g ^= g >> 4;
  g ^= g >> 8;
  g ^= g >> 16;
  return g;
}

/// Decodes one row: code[x] = binary code word, weak[x] = number of weak bits,
/// max_diff[x] = max_b |d_b|, min_diff[x] (if not null) = min_b |d_b|.
void gray_code_row(const GrayRows& rows, int width, float min_diff_dn, std::int32_t* code,
                   std::uint8_t* weak, float* max_diff, float* min_diff = nullptr);

/// The order correction described above. Returns the corrected word (c, c-1 or c+1).
/// `words` = number of valid code words; `x` selects the pixel in `rows`.
[[nodiscard]] int correct_gray_word(int c, double t_px, double word_px, int words,
                                    const GrayRows& rows, int x, float max_diff, double weak_ratio);

/// Boundary rule (gray_phase) for a pixel that the fine code puts within its own uncertainty of a
/// word boundary, t_px ~ 0 or ~ word_px: there the fine code cannot tell on which side of the
/// boundary the pixel lies, and the two readings it allows are a whole word apart, at the lower
/// boundary of word c (c-1|c) or at the upper one (c|c+1). The Gray bits tell which: near a
/// boundary its separating bit is mixed (|d| reduced by blur or by the pixel straddling the
/// edge), while the other boundary's bit, a word away, is at full strength. Returns +1 (upper)
/// when |d| of bit ctz(c+1) is below |d| of bit ctz(c) by more than margin_dn, -1 for the
/// reverse, 0 when they do not differ by the margin (the bits cannot tell). A boundary outside
/// the code (the lower one of word 0, the upper one of the last word) counts as max_diff.
[[nodiscard]] int nearer_gray_boundary(int c, int words, const GrayRows& rows, int x,
                                       float max_diff, float margin_dn);

/// Coordinate of the centre of code word c.
[[nodiscard]] inline double gray_word_centre(int c, double stripe_px) {
  return (c + 0.5) * stripe_px - 0.5;
}

}  // namespace inspect3d::sl
