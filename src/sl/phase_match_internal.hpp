#pragma once
// Internals of binocular phase matching (sl/phase_match.hpp): the epipolar segment of one ray,
// bilinear sampling of a coded coordinate and the 1-D crossing search (phase_match_search.cpp);
// map checks, the searched axis and the B -> A pass (phase_match_setup.cpp). Used by
// src/sl/phase_match*.cpp only.
#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>

#include <Eigen/Core>
#include <cstdint>
#include <limits>
#include <optional>
#include <vector>

#include "inspect3d/core/camera.hpp"
#include "inspect3d/core/pattern.hpp"
#include "inspect3d/sl/phase_match.hpp"
#include "inspect3d/sl/triangulation.hpp"

namespace inspect3d::sl::phase_match_detail {

/// One camera's searched coordinate (and the other one when it is checked), row-major.
struct CodeGrid {
  int width = 0, height = 0;
  const float* code = nullptr;
  const float* sigma = nullptr;  ///< 1 sigma of code; nullptr = unknown (uncertainty NaN)
  const float* other = nullptr;  ///< the other coded axis, nullptr = not checked
  const std::uint8_t* valid = nullptr;
  double max_step = 4.0;  ///< PhaseMatchParams::max_step_px
};

/// Bilinear value at a sub-pixel position: ok when the 4 pixels are valid and within max_step.
struct CodeSample {
  bool ok = false;
  double code = 0.0;
  double var = 0.0;  ///< sum_i w_i^2 sigma_i^2 (variance of the interpolated code)
  double other = 0.0;
};
[[nodiscard]] CodeSample sample_code(const CodeGrid& g, double u, double v);

/// Matching from camera `from` into camera `to`.
struct Epipolar {
  Eigen::Matrix3d to_R_from;  ///< rotation of to_from_from
  Eigen::Vector3d to_t_from;  ///< from's centre in the to frame
  const PinholeModel* to = nullptr;
  Eigen::Vector2d box_min, box_max;  ///< to's image in its undistorted normalized plane
  double step_n = 0.0;               ///< sample spacing in that plane
  double min_range = 0.0, max_range = 0.0, min_depth_to = 0.0;
};
[[nodiscard]] Epipolar make_epipolar(const PosedDevice& from, const PosedDevice& to,
                                     const PhaseMatchParams& p);

enum class LineOutcome : std::uint8_t { Found, NoCrossing, Ambiguous, Jump, OtherAxis };

struct LineMatch {
  LineOutcome outcome = LineOutcome::NoCrossing;
  Eigen::Vector2d xn{0, 0};     ///< match in to's undistorted normalized plane
  Eigen::Vector2d uv{0, 0};     ///< the same, distorted to's pixels
  Eigen::Vector2d dir_n{0, 0};  ///< unit direction of the segment in the normalized plane
  double slope = 0.0;           ///< d code / d s, s in normalized units along dir_n
  double var_code = 0.0;        ///< variance of to's interpolated code at the match
  double depth = 0.0;           ///< distance of the match along from's ray, mm
};

/// The code value to find on the line and (two axes) the other axis' value.
struct LineTarget {
  double code = 0.0;
  double other = 0.0;
  double other_tolerance = 0.0;
  /// Depth (mm along from's ray) of the previous pixel's match in the row, NaN = none: the
  /// search tries a window around it first (surfaces are mostly continuous), then the segment.
  double hint_depth = std::numeric_limits<double>::quiet_NaN();
};

/// Reusable search buffers (one per thread's block of rows): the samples of the current segment,
/// stamped with the call's generation so that they need no clearing per pixel.
struct SearchScratch {
  std::vector<CodeSample> samples;
  std::vector<std::uint32_t> stamp;
  std::uint32_t generation = 0;
};

/// Searches the epipolar segment of the ray `dir_from` (unit, from's frame, through from's
/// centre) in `to_grid`. `scratch` is reused between calls (no allocation per pixel).
[[nodiscard]] LineMatch search_line(const Epipolar& e, const CodeGrid& to_grid,
                                    const Eigen::Vector3d& dir_from, const LineTarget& target,
                                    SearchScratch& scratch);

/// Rows of a grid in parallel (oneTBB; `threads` > 0 runs in an arena of that size); body(y,
/// scratch) gets one search buffer per block of rows.
template <typename Body>
void for_each_row(int height, int threads, const Body& body) {
  const auto loop = [&] {
    tbb::parallel_for(tbb::blocked_range<int>(0, height, 4), [&](const tbb::blocked_range<int>& r) {
      SearchScratch scratch;
      for (int y = r.begin(); y != r.end(); ++y) body(y, scratch);
    });
  };
  if (threads > 0) {
    tbb::task_arena arena(threads);
    arena.execute(loop);
  } else {
    loop();
  }
}

/// InputError naming `which` ("map_a") when the map's size or planes differ from its camera's.
void check_map(const ProjectorMap& m, const PosedDevice& cam, const char* which);
/// The searched axis (file comment of sl/phase_match.hpp, "Axes"); InputError when `requested`
/// names an axis a map does not code. Both maps must code at least one common axis.
[[nodiscard]] Axis choose_axis(const ProjectorMap& ma, const ProjectorMap& mb, const PosedDevice& a,
                               const PosedDevice& b, SearchAxis requested);
/// The map's `axis` (and, with check_other, the other axis) as a grid for sample_code.
[[nodiscard]] CodeGrid make_grid(const ProjectorMap& m, Axis axis, bool check_other,
                                 double max_step);
/// Pixel i's code (and other axis) as the target of a search, with the row's hint.
[[nodiscard]] LineTarget target_at(const CodeGrid& g, size_t i, double tolerance,
                                   double hint_depth);
/// Every valid pixel of `from` matched into `to` (rays of `from`): to's pixel, NaN where none.
void match_all(const CodeGrid& from, const CodeGrid& to, const CameraRays& rays, const Epipolar& e,
               const PhaseMatchParams& p, ImageF& mx, ImageF& my);
/// The match map (bx, by) interpolated at the sub-pixel uv over the pixels that have a match.
[[nodiscard]] std::optional<Eigen::Vector2d> back_match(const ImageF& bx, const ImageF& by,
                                                        const Eigen::Vector2d& uv);

}  // namespace inspect3d::sl::phase_match_detail
