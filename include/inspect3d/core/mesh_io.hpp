#pragma once
// Triangle mesh files, chosen by extension (case-insensitive):
//   .obj  Wavefront OBJ via tinyobjloader (polygons fan-triangulated, all vertices kept, also
//         those no face uses, as in the Stanford bunny);
//   .stl  ASCII or binary STL (identical corner positions merged into shared vertices);
//   .ply  via read_ply (vertices and faces; other vertex attributes are dropped);
//   .step/.stp  via read_step (step_io.hpp) with default StepParams (chordal tolerance 0.01 mm);
//         call read_step directly to choose the tolerance or to report it.
#include <filesystem>

#include "inspect3d/core/mesh.hpp"

namespace inspect3d {

/// Throws InputError naming the file on a missing file, unknown extension or malformed content
/// (including face indices outside the vertex range).
[[nodiscard]] TriangleMesh read_mesh(const std::filesystem::path& path);

/// Writes .ply (binary little-endian) or .stl (binary, with per-face normals) by extension,
/// atomically. Other extensions -> InputError.
void write_mesh(const std::filesystem::path& path, const TriangleMesh& mesh);

}  // namespace inspect3d
