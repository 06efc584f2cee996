#pragma once
// Point cloud files by extension (case-insensitive), for the commands that write or read clouds:
//   .ply  PLY (ply.hpp), binary little endian or ASCII; every attribute; organized clouds keep
//         their grid, invalid grid points are NaN.
//   .pcd  PCD (pcd.hpp), binary or ASCII; every attribute; organized clouds keep their grid,
//         invalid points are NaN.
//   .xyz  text, one "x y z" line per valid point (Open3D's and CloudCompare's plain xyz).
//   .csv  text, a header line naming the columns, then one line per valid point:
//         x,y,z[,nx,ny,nz][,red,green,blue][,<each scalar field>].
// XYZ and CSV hold no grid and no invalid point: they are written from
// PointCloud::valid_points(), in world coordinates (origin + position) as doubles' shortest text.
// Any other extension is an InputError naming it, raised before anything is written.
#include <filesystem>
#include <string_view>

#include "inspect3d/core/point_cloud.hpp"

namespace inspect3d {

enum class CloudFormat { Ply, Pcd, Xyz, Csv };

/// The format of `path`'s extension. InputError naming the path and the extension otherwise.
[[nodiscard]] CloudFormat cloud_format_of(const std::filesystem::path& path);
/// "ply", "pcd", "xyz" or "csv".
[[nodiscard]] std::string_view cloud_format_name(CloudFormat format);

struct CloudWriteOptions {
  bool ascii = false;  ///< PLY and PCD: text data instead of binary (XYZ and CSV are text)
};

/// Writes `cloud` atomically in the format of the extension of `path`.
void write_cloud(const std::filesystem::path& path, const PointCloud& cloud,
                 const CloudWriteOptions& options = {});

/// Reads a cloud in the format of the extension of `path` (PLY faces are dropped). XYZ lines
/// starting with '#' are comments and columns after the third are ignored; CSV (comma-separated,
/// no quoting) needs x, y and z columns, reads nx ny nz as normals, red green blue (integers
/// 0..255) as colours and every other column as a scalar field. Throws InputError naming the
/// file and line.
[[nodiscard]] PointCloud read_cloud(const std::filesystem::path& path);

/// The text formats on their own (cloud_io_text.cpp).
void write_xyz(const std::filesystem::path& path, const PointCloud& cloud);
void write_csv(const std::filesystem::path& path, const PointCloud& cloud);
[[nodiscard]] PointCloud read_xyz(const std::filesystem::path& path);
[[nodiscard]] PointCloud read_csv(const std::filesystem::path& path);

}  // namespace inspect3d
