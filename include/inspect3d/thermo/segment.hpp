#pragma once
// Flaw segmentation on a contrast map: detection by a noise threshold and 8-connected
// components, then sizing of each component by the -6 dB rule of NDT (the flaw is where the
// contrast is at least half of the component's peak), which measures a flaw's footprint
// independently of how far above the noise it is.
#include <string>
#include <vector>

#include "inspect3d/core/image.hpp"

namespace inspect3d::thermo {

enum class Polarity { Positive, Negative, Either };

struct SegmentParams {
  /// |contrast| above this is flaw; 0: automatic, sigma_factor robust standard deviations of
  /// the map (1.4826 * median absolute deviation from the median: the flaws must be a minority).
  double threshold = 0.0;
  double sigma_factor = 4.0;  ///< 4 sigma: ~6e-5 false pixels per pixel for Gaussian noise
  /// Noise standard deviation of the map; 0: robust sigma of the whole map.
  double noise_sigma = 0.0;
  /// Sizing: keep the pixels of a component at >= this fraction of its peak |contrast| (the
  /// largest 3 x 3 mean inside it); 0.5 is -6 dB. 0: keep the whole detected component.
  double size_fraction = 0.5;
  Polarity polarity = Polarity::Either;
  int min_area_px = 9;  ///< smaller components are dropped (isolated noisy pixels)
};

struct Flaw {
  int x_min = 0, y_min = 0, x_max = 0, y_max = 0;  ///< pixel bounds, inclusive
  int area_px = 0;
  double centroid_x = 0.0;  ///< pixels (pixel (0,0) = centre of the top-left pixel)
  double centroid_y = 0.0;
  double mean_contrast = 0.0;  ///< signed, map units
  double peak_contrast = 0.0;  ///< largest |contrast|, signed
  ImageU8 mask;                ///< 255 on the flaw's pixels (after sizing)
  ImageU8 detected;            ///< 255 on the detected component (before sizing)
};

struct SegmentResult {
  double threshold = 0.0;   ///< the one applied
  std::vector<Flaw> flaws;  ///< largest |mean contrast| x area first
  std::string reason;       ///< why there are none, when there are none
};

[[nodiscard]] SegmentResult segment_flaws(const ImageF& contrast, const SegmentParams& params = {});

/// Intersection over union of two masks (> 0 = in); 0 when both are empty.
[[nodiscard]] double mask_iou(const ImageU8& a, const ImageU8& b);

}  // namespace inspect3d::thermo
