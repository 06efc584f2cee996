#include "inspect3d/core/mesh_io.hpp"

#include <tiny_obj_loader.h>

#include <algorithm>
#include <cctype>

#include "core/io_detail.hpp"
#include "core/stl_detail.hpp"
#include "inspect3d/core/atomic_file.hpp"
#include "inspect3d/core/error.hpp"
#include "inspect3d/core/ply.hpp"
#include "inspect3d/core/step_io.hpp"

namespace inspect3d {

namespace fs = std::filesystem;

namespace {

std::string lower_extension(const fs::path& path) {
  std::string ext = path.extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return ext;
}

// The OBJ text without tinyobjloader's "vw" (skin weight) lines: no Wavefront OBJ feature we use,
// and tinyobjloader casts their joint id from float to int unchecked (UB for "vw o 9e9", found
// by fuzz/fuzz_obj; fuzz/findings/README.md).
std::string without_skin_weights(const std::string& text) {
  std::string out;
  out.reserve(text.size());
  size_t begin = 0;
  while (begin < text.size()) {
    // tinyobjloader ends a line at '\n' and at '\r' alike, so both start a new one here too.
    size_t end = text.find_first_of("\r\n", begin);
    end = end == std::string::npos ? text.size() : end + 1;
    const size_t first = text.find_first_not_of(" \t", begin);
    const bool skin = first != std::string::npos && first + 2 < end &&
                      text.compare(first, 2, "vw") == 0 &&
                      (text[first + 2] == ' ' || text[first + 2] == '\t');
    if (!skin) out.append(text, begin, end - begin);
    begin = end;
  }
  return out;
}

TriangleMesh read_obj(const fs::path& path) {
  const std::string file = path.string();
  if (!fs::exists(path)) throw input_error(file, "", "no such file");
  tinyobj::ObjReaderConfig config;
  config.triangulate = false;  // fanned below, so the index checks see every polygon
  config.vertex_color = false;
  tinyobj::ObjReader reader;
  // Materials are not used, so no .mtl file is read.
  if (!reader.ParseFromString(without_skin_weights(read_text_file(path)), "", config))
    throw input_error(file, "", "cannot parse OBJ: " + reader.Error());
  TriangleMesh mesh;
  // All vertices are kept, also those no face uses (the bunny has 1,113 of them), so indices in
  // the file stay valid and vertex counts match other tools.
  const auto& v = reader.GetAttrib().vertices;
  mesh.vertices.resize(v.size() / 3);
  for (size_t i = 0; i < mesh.vertices.size(); ++i)
    mesh.vertices[i] = Eigen::Vector3f(v[3 * i], v[3 * i + 1], v[3 * i + 2]);
  const int nv = static_cast<int>(mesh.vertices.size());
  for (const auto& shape : reader.GetShapes()) {
    size_t first = 0;
    for (size_t f = 0; f < shape.mesh.num_face_vertices.size(); ++f) {
      const size_t corners = shape.mesh.num_face_vertices[f];
      if (first + corners > shape.mesh.indices.size())
        throw input_error(file, "shape '" + shape.name + "'", "face list is inconsistent");
      for (size_t c = 0; c < corners; ++c) {
        const int idx = shape.mesh.indices[first + c].vertex_index;
        if (idx < 0 || idx >= nv)
          throw input_error(file, "shape '" + shape.name + "' face " + std::to_string(f),
                            "vertex index " + std::to_string(idx + 1) + " outside the " +
                                std::to_string(nv) + " vertices (1-based)");
      }
      for (size_t c = 1; c + 1 < corners; ++c)
        mesh.triangles.emplace_back(shape.mesh.indices[first].vertex_index,
                                    shape.mesh.indices[first + c].vertex_index,
                                    shape.mesh.indices[first + c + 1].vertex_index);
      first += corners;
    }
  }
  return mesh;
}

TriangleMesh read_mesh_unguarded(const fs::path& path) {
  const std::string ext = lower_extension(path);
  if (ext == ".obj") return read_obj(path);
  if (ext == ".stl") return stl_detail::read_stl(path);
  if (ext == ".ply") {
    PlyContents ply = read_ply(path);
    TriangleMesh mesh;
    mesh.vertices = std::move(ply.cloud.positions);
    mesh.triangles = std::move(ply.triangles);
    return mesh;
  }
  if (ext == ".step" || ext == ".stp") return read_step(path).mesh;
  throw input_error(path.string(), "extension",
                    "unknown mesh format '" + ext + "' (expected .obj, .stl, .ply, .step or .stp)");
}

}  // namespace

TriangleMesh read_mesh(const fs::path& path) {
  // tinyobjloader and the containers may throw std exceptions; only InputError leaves a reader.
  return io_detail::reader_boundary(path.string(), [&] { return read_mesh_unguarded(path); });
}

void write_mesh(const fs::path& path, const TriangleMesh& mesh) {
  const std::string ext = lower_extension(path);
  if (ext == ".ply") return write_ply(path, mesh, PlyEncoding::BinaryLittleEndian);
  if (ext == ".stl") return stl_detail::write_stl(path, mesh);
  throw input_error(path.string(), "extension",
                    "cannot write mesh format '" + ext + "' (expected .ply or .stl)");
}

}  // namespace inspect3d
