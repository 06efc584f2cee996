// Point cloud files by extension: the dispatch (the formats live in ply_*, pcd_* and
// cloud_io_text.cpp).
#include "inspect3d/core/cloud_io.hpp"

#include <algorithm>
#include <cctype>
#include <string>

#include "core/io_detail.hpp"
#include "inspect3d/core/error.hpp"
#include "inspect3d/core/pcd.hpp"
#include "inspect3d/core/ply.hpp"

namespace inspect3d {

CloudFormat cloud_format_of(const std::filesystem::path& path) {
  std::string ext = path.extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  if (ext == ".ply") return CloudFormat::Ply;
  if (ext == ".pcd") return CloudFormat::Pcd;
  if (ext == ".xyz") return CloudFormat::Xyz;
  if (ext == ".csv") return CloudFormat::Csv;
  throw input_error(path.string(), "extension",
                    "unknown point cloud format '" + path.extension().string() +
                        "' (expected .ply, .pcd, .xyz or .csv)");
}

std::string_view cloud_format_name(CloudFormat format) {
  switch (format) {
    case CloudFormat::Ply:
      return "ply";
    case CloudFormat::Pcd:
      return "pcd";
    case CloudFormat::Xyz:
      return "xyz";
    case CloudFormat::Csv:
      break;
  }
  return "csv";
}

void write_cloud(const std::filesystem::path& path, const PointCloud& cloud,
                 const CloudWriteOptions& options) {
  switch (cloud_format_of(path)) {
    case CloudFormat::Ply:
      return write_ply(path, cloud,
                       options.ascii ? PlyEncoding::Ascii : PlyEncoding::BinaryLittleEndian);
    case CloudFormat::Pcd:
      return write_pcd(path, cloud, options.ascii ? PcdEncoding::Ascii : PcdEncoding::Binary);
    case CloudFormat::Xyz:
      return write_xyz(path, cloud);
    case CloudFormat::Csv:
      return write_csv(path, cloud);
  }
}

PointCloud read_cloud(const std::filesystem::path& path) {
  switch (cloud_format_of(path)) {
    case CloudFormat::Ply:
      return read_ply(path).cloud;
    case CloudFormat::Pcd:
      return read_pcd(path);
    case CloudFormat::Xyz:
      return read_xyz(path);
    case CloudFormat::Csv:
      break;
  }
  return read_csv(path);
}

}  // namespace inspect3d
