#pragma once
// Rigid transforms, cropping, merging and centroids of point clouds, all honouring
// PointCloud::origin (world point = origin + position) and computed in double.
#include <Eigen/Geometry>
#include <cstdint>
#include <span>
#include <vector>

#include "inspect3d/core/point_cloud.hpp"

namespace inspect3d::cloud {

/// The cloud moved by `b_from_a` (its world coordinates are frame a, the result's frame b).
/// Positions and normals are rotated in double; the output origin is b_from_a * input origin, so
/// the float offsets keep their size (and their digits) however far the cloud is from zero.
/// Organization, validity, colours and scalar fields are kept.
[[nodiscard]] PointCloud transformed(const PointCloud& cloud, const Eigen::Isometry3d& b_from_a);

/// An oriented box: points p (world mm) with min <= box_from_world * p <= max, per axis.
struct CropBox {
  Eigen::Vector3d min = Eigen::Vector3d::Constant(-1e300);
  Eigen::Vector3d max = Eigen::Vector3d::Constant(1e300);
  Eigen::Isometry3d box_from_world = Eigen::Isometry3d::Identity();
  bool invert = false;  ///< keep the points outside the box instead
};

/// Indices (ascending) of the usable points (valid, finite) inside the box (outside if invert).
[[nodiscard]] std::vector<std::uint32_t> crop_box_indices(const PointCloud& cloud,
                                                          const CropBox& box);
/// The cloud restricted to crop_box_indices: unorganized, same origin, all attributes.
[[nodiscard]] PointCloud crop_box(const PointCloud& cloud, const CropBox& box);

/// The points `indices` (into cloud) as an unorganized cloud with the same origin and all
/// attributes. Throws InputError on an index out of range.
[[nodiscard]] PointCloud select(const PointCloud& cloud, std::span<const std::uint32_t> indices);

/// One unorganized cloud of all usable points of `clouds`, whose origins may differ: the result
/// takes the first cloud's origin and re-expresses the others' positions in double. Normals and
/// colours are kept when every input has them, scalar fields when every input has one of that
/// name. Throws InputError when there is no cloud or no usable point.
[[nodiscard]] PointCloud merge(std::span<const PointCloud> clouds);

/// Mean world position (mm, double) of the usable points. Throws InputError when there is none.
[[nodiscard]] Eigen::Vector3d centroid(const PointCloud& cloud);

}  // namespace inspect3d::cloud
