#pragma once
// PCL's PCD point cloud files: read (header versions .5 and 0.7; DATA ascii, binary and
// binary_compressed) and write (0.7; ascii or binary).
//
// Field mapping: x y z -> positions; normal_x normal_y normal_z -> normals; rgb / rgba (a packed
// 0x00RRGGBB word stored as float or uint32) -> colors; "_" padding is skipped; every other field
// -> a float ScalarField of the same name (fields with COUNT n > 1 -> name_0 ... name_{n-1}).
// HEIGHT > 1 gives an organized cloud. Points with a non-finite coordinate (PCL stores invalid
// points as NaN) are marked invalid; `valid` stays empty when every point is finite in an
// unorganized cloud. VIEWPOINT is checked but not applied.
#include <filesystem>

#include "inspect3d/core/point_cloud.hpp"

namespace inspect3d {

enum class PcdEncoding { Ascii, Binary };

/// Reads a PCD file. Throws InputError naming the file and the header line or data line on a
/// missing file, malformed header (unknown key or type, SIZE/TYPE/COUNT not matching FIELDS,
/// POINTS != WIDTH * HEIGHT, no DATA line), truncated or corrupt data, or non-numeric ASCII.
[[nodiscard]] PointCloud read_pcd(const std::filesystem::path& path);

/// Writes a PCD file (VERSION 0.7), atomically: FIELDS x y z (F4; F8 world coordinates origin +
/// position when the cloud has a non-zero PointCloud::origin), normal_x normal_y normal_z (F4),
/// rgb (U4, packed 0x00RRGGBB as PCL's PointXYZRGB) and every scalar field (F4, same name).
/// Organized clouds keep their grid (WIDTH x HEIGHT). PCD has no validity field: invalid points
/// are written with NaN x y z, as PCL does, and read back as invalid. Throws InputError when an
/// attribute's size does not match the points or a scalar field's name is not a usable field name.
void write_pcd(const std::filesystem::path& path, const PointCloud& cloud,
               PcdEncoding enc = PcdEncoding::Binary);

}  // namespace inspect3d
