#pragma once
// Edge points of an organized view: pixels next to a depth jump or to a pixel without a point.
// Structured light measures them worst: a pixel that straddles a silhouette mixes the fringes of
// the near and the far surface ("mixed" or "flying" pixels, errors of up to the jump itself), and
// a hole's rim is seen and lit at grazing angles. Inspection leaves them out so they cannot
// become defects.
#include <cstddef>

#include "inspect3d/core/point_cloud.hpp"

namespace inspect3d::cloud {

struct EdgeParams {
  /// Pixels within this many pixels (Chebyshev) of an edge seed are edge points. 2 covers the
  /// mixed pixel and the blur of the camera and projector optics around it.
  int margin_px = 2;
  /// A 4-neighbour farther than this x the median neighbour spacing is across a depth jump.
  double jump_factor = 4.0;
};

/// Marks the edge points of an organized cloud invalid (cloud.valid is created if empty) and
/// returns how many were marked. An unorganized cloud is left unchanged (returns 0). Throws
/// InputError for margin_px < 0 or jump_factor <= 1.
size_t remove_edge_points(PointCloud& cloud, const EdgeParams& params = {});

}  // namespace inspect3d::cloud
