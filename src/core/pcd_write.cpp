// PCD writer (PCL's format, header version 0.7): one header string, then point-major records
// (binary, little-endian as PCL writes them on x86) or one text line per point.
#include <cstring>
#include <limits>
#include <string>

#include "core/cloud_checks.hpp"
#include "core/io_detail.hpp"
#include "core/text_blocks.hpp"
#include "inspect3d/core/atomic_file.hpp"
#include "inspect3d/core/pcd.hpp"

namespace inspect3d {

namespace {

using io_detail::store;

bool far(const PointCloud& c) { return !c.origin.isZero(0.0); }

/// 0x00RRGGBB, PCL's packing of PointXYZRGB::rgb.
std::uint32_t packed(const std::array<std::uint8_t, 3>& rgb) {
  return (std::uint32_t{rgb[0]} << 16) | (std::uint32_t{rgb[1]} << 8) | rgb[2];
}

struct FieldList {
  std::string names, sizes, types, counts;
  void add(const std::string& name, int size, char type) {
    names.append(1, ' ').append(name);
    sizes.append(1, ' ').append(std::to_string(size));
    types.append(1, ' ').append(1, type);
    counts += " 1";
  }
};

std::string header(const PointCloud& c, PcdEncoding enc) {
  FieldList f;
  // Far from the world origin (PointCloud::origin): world coordinates as doubles, as write_ply.
  for (const char* axis : {"x", "y", "z"}) f.add(axis, far(c) ? 8 : 4, 'F');
  if (c.has_normals())
    for (const char* axis : {"normal_x", "normal_y", "normal_z"}) f.add(axis, 4, 'F');
  // U4 rather than PCL's F4: the same bytes, and ASCII readers take the integer as is.
  if (c.has_colors()) f.add("rgb", 4, 'U');
  for (const auto& s : c.scalars) f.add(s.name, 4, 'F');
  const int width = c.organized() ? c.width : static_cast<int>(c.size());
  return "# .PCD v0.7 - Point Cloud Data file format (written by inspect3d)\nVERSION 0.7\nFIELDS" +
         f.names + "\nSIZE" + f.sizes + "\nTYPE" + f.types + "\nCOUNT" + f.counts + "\nWIDTH " +
         std::to_string(width) + "\nHEIGHT " + std::to_string(c.organized() ? c.height : 1) +
         "\nVIEWPOINT 0 0 0 1 0 0 0\nPOINTS " + std::to_string(c.size()) + "\nDATA " +
         (enc == PcdEncoding::Ascii ? "ascii" : "binary") + "\n";
}

size_t record_size(const PointCloud& c) {
  return (far(c) ? 24 : 12) + (c.has_normals() ? 12 : 0) + (c.has_colors() ? 4 : 0) +
         4 * c.scalars.size();
}

/// Coordinate k of point i as written: NaN for an invalid point (PCD has no validity field;
/// PCL marks invalid points by NaN), world coordinates when the cloud has an origin.
double coordinate(const PointCloud& c, size_t i, int k) {
  if (!c.is_valid(i)) return std::numeric_limits<double>::quiet_NaN();
  return c.origin[k] + static_cast<double>(c.positions[i][k]);
}

void write_binary(const PointCloud& c, io_detail::FileWriter& out) {
  const bool swap = io_detail::needs_swap(true), world = far(c);
  out.records(record_size(c), c.size(), [&](char* p, size_t i) {
    for (int k = 0; k < 3; ++k) {
      const double v = coordinate(c, i, k);
      p = world ? store(p, v, swap) : store(p, static_cast<float>(v), swap);
    }
    if (c.has_normals())
      for (int k = 0; k < 3; ++k) p = store(p, c.normals[i][k], swap);
    if (c.has_colors()) p = store(p, packed(c.colors[i]), swap);
    for (const auto& s : c.scalars) p = store(p, s.values[i], swap);
  });
}

void write_ascii(const PointCloud& c, io_detail::FileWriter& out) {
  io_detail::TextBlocks text(out);
  const bool world = far(c);
  for (size_t i = 0; i < c.size(); ++i) {
    for (int k = 0; k < 3; ++k) {
      const double v = coordinate(c, i, k);
      world ? text.number(v) : text.number(static_cast<float>(v));
    }
    if (c.has_normals())
      for (int k = 0; k < 3; ++k) text.number(c.normals[i][k]);
    if (c.has_colors()) text.integer(packed(c.colors[i]));
    for (const auto& s : c.scalars) text.number(s.values[i]);
    text.end_line();
  }
  text.flush();
}

}  // namespace

void write_pcd(const std::filesystem::path& path, const PointCloud& cloud, PcdEncoding enc) {
  const std::string file = path.string();
  io_detail::check_cloud_sizes(cloud, file);
  // Names read_pcd maps to positions, normals or colours, and PCL's padding name.
  io_detail::check_scalar_names(
      cloud, file, {"x", "y", "z", "normal_x", "normal_y", "normal_z", "rgb", "rgba", "_"});
  write_atomically(path, [&](const std::filesystem::path& tmp) {
    io_detail::FileWriter out(tmp, path);
    out.write(header(cloud, enc));
    if (enc == PcdEncoding::Ascii)
      write_ascii(cloud, out);
    else
      write_binary(cloud, out);
    out.close();
  });
}

}  // namespace inspect3d
