#pragma once
// PLY point clouds and meshes (Turk's PLY 1.0: ascii, binary_little_endian, binary_big_endian).
//
// Reading maps vertex properties by name:
//   x y z -> positions; nx ny nz -> normals; red green blue (or r g b, diffuse_red ...) -> colors;
//   valid -> PointCloud::valid (value != 0); every other vertex property -> a float ScalarField of
//   the same name. Faces come from `face` elements with a `vertex_indices` (or `vertex_index`) list
//   and are fan-triangulated. Other elements are skipped.
// Invalid points: a vertex with a non-finite coordinate is invalid (its position stays as read,
// NaN); organized clouds always get a validity array. Files with a `valid` property (unorganized
// clouds, and organized ones written before NaN marked the holes) read as before.
// Organized clouds carry their grid in a header line `obj_info inspect3d_grid W H`, so they
// round-trip through write_ply/read_ply.
#include <Eigen/Core>
#include <filesystem>
#include <vector>

#include "inspect3d/core/mesh.hpp"
#include "inspect3d/core/point_cloud.hpp"

namespace inspect3d {

enum class PlyEncoding { Ascii, BinaryLittleEndian, BinaryBigEndian };

struct PlyContents {
  PointCloud cloud;                        ///< vertices with all their attributes
  std::vector<Eigen::Vector3i> triangles;  ///< indices into cloud, empty without faces
};

/// Reads a PLY file. Throws InputError naming the file and the header line, element or data line
/// on missing files, malformed headers, truncated data, non-numeric ASCII values or face indices
/// outside the vertex range. Element counts are checked against the file size before anything is
/// allocated.
[[nodiscard]] PlyContents read_ply(const std::filesystem::path& path);

/// Writes positions (float; double world coordinates origin + position when the cloud has a
/// non-zero PointCloud::origin), normals (float nx ny nz), colors (uchar red green blue) and every
/// scalar field (float), atomically. Invalid points of an organized cloud are written with NaN
/// x y z (PCL's and Open3D's convention, so other tools see no point there rather than one at the
/// origin); an unorganized cloud with a validity array gets a `valid` property (uchar 0/1)
/// instead, because its flagged points are real points whose positions must survive.
/// Throws InputError when a scalar field's name is not a usable PLY property name.
void write_ply(const std::filesystem::path& path, const PointCloud& cloud,
               PlyEncoding enc = PlyEncoding::BinaryLittleEndian);

/// Writes vertices (float x y z) and faces (list uchar int vertex_indices), atomically.
void write_ply(const std::filesystem::path& path, const TriangleMesh& mesh,
               PlyEncoding enc = PlyEncoding::BinaryLittleEndian);

}  // namespace inspect3d
