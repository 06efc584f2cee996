#pragma once
// The result of decoding a structured-light capture for one camera: per camera pixel, the
// projector coordinates (up = column, vp = row, projector pixel-centre convention) it sees.
#include <string>

#include "inspect3d/core/image.hpp"

namespace inspect3d::sl {

struct ProjectorMap {
  int width = 0;
  int height = 0;
  bool has_up = false;  ///< the sequence coded the projector x axis
  bool has_vp = false;  ///< the sequence coded the projector y axis
  ImageF up;            ///< projector column (px), NaN where not decoded
  ImageF vp;            ///< projector row (px), NaN where not decoded
  ImageF sigma_up;      ///< 1-sigma uncertainty of up (projector px), from modulation and noise
  ImageF sigma_vp;
  ImageU8 valid;       ///< 1 where every coded axis decoded and passed the quality checks
  ImageF texture;      ///< mean intensity (DN), for colouring clouds
  ImageF modulation;   ///< fringe (or white-black) contrast, DN
  std::string status;  ///< empty on success, else the reason (e.g. "no valid pixels")

  [[nodiscard]] size_t count_valid() const;
  /// Why a map with no valid pixel is empty, for a message: "no valid pixels in the projector
  /// map", with the decoder's status after it unless that already says so.
  [[nodiscard]] std::string empty_reason() const;
};

}  // namespace inspect3d::sl
