// PLY writer: one header string, then the records built in one buffer and written at once.
#include <array>
#include <limits>
#include <string>

#include "core/cloud_checks.hpp"
#include "core/io_detail.hpp"
#include "core/text_blocks.hpp"
#include "inspect3d/core/atomic_file.hpp"
#include "inspect3d/core/error.hpp"
#include "inspect3d/core/ply.hpp"

namespace inspect3d {

namespace {

using io_detail::append_number;
using io_detail::store;
using io_detail::TextBlocks;

void check_cloud(const PointCloud& c, const std::string& file) {
  io_detail::check_cloud_sizes(c, file);
  // Names the reader maps to positions, normals, colours or validity: a scalar field with one of
  // them would not read back as a scalar field.
  io_detail::check_scalar_names(c, file,
                                {"x", "y", "z", "nx", "ny", "nz", "red", "green", "blue", "r", "g",
                                 "b", "valid", "diffuse_red", "diffuse_green", "diffuse_blue"});
}

const char* format_name(PlyEncoding enc) {
  switch (enc) {
    case PlyEncoding::Ascii:
      return "ascii";
    case PlyEncoding::BinaryBigEndian:
      return "binary_big_endian";
    case PlyEncoding::BinaryLittleEndian:
      break;
  }
  return "binary_little_endian";
}

std::string header_start(PlyEncoding enc) {
  return std::string("ply\nformat ") + format_name(enc) + " 1.0\ncomment written by inspect3d\n";
}

bool far(const PointCloud& c) { return !c.origin.isZero(0.0); }

// Organized clouds mark an invalid grid point by NaN coordinates (PCL's and Open3D's convention:
// a reader that knows nothing of `valid` sees no point there, not one at the origin). Unorganized
// clouds keep a `valid` property: their flagged points are real points (a model's points without
// a normal), and their positions must survive the round trip.
bool nan_for_invalid(const PointCloud& c) { return c.organized() && !c.valid.empty(); }
bool valid_property(const PointCloud& c) { return !c.organized() && !c.valid.empty(); }

std::string cloud_header(const PointCloud& c, PlyEncoding enc) {
  std::string h = header_start(enc);
  if (c.organized())
    h += "obj_info inspect3d_grid " + std::to_string(c.width) + " " + std::to_string(c.height) +
         "\n";
  h += "element vertex " + std::to_string(c.size()) + "\n";
  // A cloud with an origin (PointCloud::origin) is written in world coordinates; doubles keep
  // the float offsets' detail for data far from the world origin.
  h += far(c) ? "property double x\nproperty double y\nproperty double z\n"
              : "property float x\nproperty float y\nproperty float z\n";
  if (c.has_normals()) h += "property float nx\nproperty float ny\nproperty float nz\n";
  if (c.has_colors()) h += "property uchar red\nproperty uchar green\nproperty uchar blue\n";
  if (valid_property(c)) h += "property uchar valid\n";
  for (const auto& s : c.scalars) h += "property float " + s.name + "\n";
  return h + "end_header\n";
}

size_t binary_record_size(const PointCloud& c) {
  return (far(c) ? 24 : 12) + (c.has_normals() ? 12 : 0) + (c.has_colors() ? 3 : 0) +
         (valid_property(c) ? 1 : 0) + 4 * c.scalars.size();
}

void write_binary_cloud(const PointCloud& c, bool swap, io_detail::FileWriter& out) {
  const bool world = far(c), nan_invalid = nan_for_invalid(c), flag = valid_property(c);
  constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
  out.records(binary_record_size(c), c.size(), [&](char* p, size_t i) {
    const bool hole = nan_invalid && !c.valid[i];
    for (int k = 0; k < 3; ++k) {
      if (world)
        p = store(p, hole ? kNaN : c.origin[k] + c.positions[i][k], swap);
      else
        p = store(p, hole ? static_cast<float>(kNaN) : c.positions[i][k], swap);
    }
    if (c.has_normals())
      for (int k = 0; k < 3; ++k) p = store(p, c.normals[i][k], swap);
    if (c.has_colors())
      for (int k = 0; k < 3; ++k) *p++ = static_cast<char>(c.colors[i][k]);
    if (flag) *p++ = static_cast<char>(c.valid[i] ? 1 : 0);
    for (const auto& s : c.scalars) p = store(p, s.values[i], swap);
  });
}

void write_ascii_cloud(const PointCloud& c, io_detail::FileWriter& out) {
  TextBlocks text(out);
  const bool world = far(c), nan_invalid = nan_for_invalid(c), flag = valid_property(c);
  for (size_t i = 0; i < c.size(); ++i) {
    const bool hole = nan_invalid && !c.valid[i];
    for (int k = 0; k < 3; ++k) {
      if (hole)
        text.number(std::numeric_limits<float>::quiet_NaN());
      else if (world)
        text.number(c.origin[k] + static_cast<double>(c.positions[i][k]));
      else
        text.number(c.positions[i][k]);
    }
    if (c.has_normals())
      for (int k = 0; k < 3; ++k) text.number(c.normals[i][k]);
    if (c.has_colors())
      for (int k = 0; k < 3; ++k) text.integer(c.colors[i][k]);
    if (flag) text.integer(c.valid[i] ? 1 : 0);
    for (const auto& s : c.scalars) text.number(s.values[i]);
    text.end_line();
  }
  text.flush();
}

void check_mesh(const TriangleMesh& m, const std::string& file) {
  const auto n = static_cast<long long>(m.vertices.size());
  for (size_t f = 0; f < m.triangles.size(); ++f)
    for (int k = 0; k < 3; ++k)
      if (m.triangles[f][k] < 0 || m.triangles[f][k] >= n)
        throw input_error(file, "triangle " + std::to_string(f),
                          "index " + std::to_string(m.triangles[f][k]) + " outside the " +
                              std::to_string(n) + " vertices");
}

std::string mesh_header(const TriangleMesh& m, PlyEncoding enc) {
  return header_start(enc) + "element vertex " + std::to_string(m.vertices.size()) +
         "\nproperty float x\nproperty float y\nproperty float z\nelement face " +
         std::to_string(m.triangles.size()) +
         "\nproperty list uchar int vertex_indices\nend_header\n";
}

void write_mesh_data(const TriangleMesh& m, PlyEncoding enc, io_detail::FileWriter& out) {
  if (enc == PlyEncoding::Ascii) {
    TextBlocks text(out);
    for (const auto& v : m.vertices) {
      for (int k = 0; k < 3; ++k) text.number(v[k]);
      text.end_line();
    }
    for (const auto& t : m.triangles) {
      text.integer(3);
      for (int k = 0; k < 3; ++k) text.integer(t[k]);
      text.end_line();
    }
    return text.flush();
  }
  const bool swap = io_detail::needs_swap(enc == PlyEncoding::BinaryLittleEndian);
  out.records(12, m.vertices.size(), [&](char* p, size_t i) {
    for (int k = 0; k < 3; ++k) p = store(p, m.vertices[i][k], swap);
  });
  out.records(13, m.triangles.size(), [&](char* p, size_t i) {
    *p++ = 3;
    for (int k = 0; k < 3; ++k) p = store(p, static_cast<std::int32_t>(m.triangles[i][k]), swap);
  });
}

/// Runs write_body(writer) on a temporary file that replaces `path` once complete.
template <typename Body>
void write_file(const std::filesystem::path& path, const std::string& header, Body&& write_body) {
  write_atomically(path, [&](const std::filesystem::path& tmp) {
    io_detail::FileWriter out(tmp, path);
    out.write(header);
    write_body(out);
    out.close();
  });
}

}  // namespace

void write_ply(const std::filesystem::path& path, const PointCloud& cloud, PlyEncoding enc) {
  check_cloud(cloud, path.string());
  write_file(path, cloud_header(cloud, enc), [&](io_detail::FileWriter& out) {
    if (enc == PlyEncoding::Ascii) return write_ascii_cloud(cloud, out);
    write_binary_cloud(cloud, io_detail::needs_swap(enc == PlyEncoding::BinaryLittleEndian), out);
  });
}

void write_ply(const std::filesystem::path& path, const TriangleMesh& mesh, PlyEncoding enc) {
  check_mesh(mesh, path.string());
  write_file(path, mesh_header(mesh, enc),
             [&](io_detail::FileWriter& out) { write_mesh_data(mesh, enc, out); });
}

}  // namespace inspect3d
