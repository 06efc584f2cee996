#pragma once
// Principal component thermography (PCT; N. Rajic, "Principal component thermography for flaw
// contrast enhancement and flaw depth characterisation in composite structures", Composite
// Structures 58, 2002): each pixel's history is standardised (mean 0, standard deviation 1 over
// the frames), the frames x pixels matrix A is decomposed (A = U S V^T), and the rows of V^T
// (empirical orthogonal functions) are shown as images. Computed through the frames x frames
// matrix A A^T, whose eigenvectors are U: cheap when there are fewer frames than pixels.
#include <vector>

#include "inspect3d/core/image.hpp"
#include "inspect3d/thermo/thermogram.hpp"

namespace inspect3d::thermo {

struct PctParams {
  int components = 6;    ///< EOF images kept (the first few carry the flaws)
  int first_frame = -1;  ///< -1: as PPT (after the flash), else the first frame used
};

struct PctResult {
  int width = 0;
  int height = 0;
  int first_frame = 0;
  std::vector<ImageF> eofs;                   ///< spatial components, unit norm, strongest first
  std::vector<std::vector<double>> profiles;  ///< temporal profile (unit norm) of each EOF
  std::vector<double> explained;              ///< fraction of the total variance per component
};

/// PCT of the thermogram. A pixel with a constant history contributes zeros. The sign of each
/// component is fixed (largest |profile| entry positive) so results are deterministic.
[[nodiscard]] PctResult run_pct(const Thermogram& t, const PctParams& params = {});

}  // namespace inspect3d::thermo
