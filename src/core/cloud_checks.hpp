#pragma once
// Checks every cloud writer (PLY, PCD, XYZ, CSV) makes before writing (internal to
// inspect3d_core): attribute arrays sized like the points, a grid that matches, and scalar field
// names that the format can hold and that read back as the same field.
#include <initializer_list>
#include <string>
#include <string_view>

#include "inspect3d/core/point_cloud.hpp"

namespace inspect3d::io_detail {

/// InputError naming `file` when normals, colors, valid or a scalar field has a size other than
/// 0 (optional arrays) or the point count, or when width x height does not match an organized
/// cloud's point count.
void check_cloud_sizes(const PointCloud& cloud, const std::string& file);

/// InputError naming `file` and the field when a scalar field's name is empty, has a byte outside
/// printable ASCII or one of `forbidden_chars`, is one of `reserved` (names the format's reader
/// maps to positions, normals, colours or validity) or repeats an earlier field's name.
void check_scalar_names(const PointCloud& cloud, const std::string& file,
                        std::initializer_list<std::string_view> reserved,
                        std::string_view forbidden_chars = "");

}  // namespace inspect3d::io_detail
