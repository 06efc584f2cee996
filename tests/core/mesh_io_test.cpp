#include "inspect3d/core/mesh_io.hpp"

#include <gtest/gtest.h>

#include <map>

#include "core/io_test_util.hpp"

using namespace inspect3d;
using inspect3d::test::append_little_endian;
using inspect3d::test::expect_input_error;

namespace {

class MeshIo : public inspect3d::test::ScratchDir {};

/// The cube [0, 1]^3 with 8 shared corners and 12 outward triangles.
TriangleMesh unit_cube() {
  TriangleMesh m;
  for (int i = 0; i < 8; ++i)
    m.vertices.emplace_back(static_cast<float>(i & 1), static_cast<float>((i >> 1) & 1),
                            static_cast<float>((i >> 2) & 1));
  m.triangles = {{0, 2, 1}, {1, 2, 3}, {4, 5, 6}, {5, 7, 6}, {0, 1, 4}, {1, 5, 4},
                 {2, 6, 3}, {3, 6, 7}, {0, 4, 2}, {2, 4, 6}, {1, 3, 5}, {3, 7, 5}};
  return m;
}

/// Same triangles in the same order with the same corner positions (indices may differ).
void expect_same_geometry(const TriangleMesh& a, const TriangleMesh& b) {
  ASSERT_EQ(a.triangles.size(), b.triangles.size());
  for (size_t f = 0; f < a.triangles.size(); ++f)
    for (int k = 0; k < 3; ++k)
      EXPECT_EQ(a.vertices[a.triangles[f][k]], b.vertices[b.triangles[f][k]]) << f;
}

/// Number of undirected edges, and whether each is shared by exactly two triangles.
std::pair<size_t, bool> edge_census(const TriangleMesh& m) {
  std::map<std::pair<int, int>, int> uses;
  for (const auto& t : m.triangles)
    for (int k = 0; k < 3; ++k) {
      const int a = t[k], b = t[(k + 1) % 3];
      ++uses[{std::min(a, b), std::max(a, b)}];
    }
  bool closed = true;
  for (const auto& [edge, n] : uses) closed = closed && n == 2;
  return {uses.size(), closed};
}

}  // namespace

TEST_F(MeshIo, StlAndPlyRoundTripKeepGeometryAndShareVertices) {
  const TriangleMesh cube = unit_cube();
  for (const char* name : {"cube.stl", "cube.PLY", "cube.STL"}) {
    SCOPED_TRACE(name);
    write_mesh(path(name), cube);
    const TriangleMesh back = read_mesh(path(name));
    EXPECT_EQ(back.vertices.size(), 8u);  // STL stores 36 corners; merging restores 8
    expect_same_geometry(cube, back);
  }
}

TEST_F(MeshIo, ReadsAsciiStlAndMergesSignedZero) {
  const std::string f =
      "solid square\n"
      "  facet normal 0 0 1\n    outer loop\n      vertex 0 0 0\n      vertex 1 0 0\n"
      "      vertex 1 1 0\n    endloop\n  endfacet\n"
      "  facet normal 0 0 1\r\n    outer loop\r\n      vertex -0 0 0\r\n      vertex 1 1 -0\r\n"
      "      vertex 0 1 0\r\n    endloop\r\n  endfacet\r\n"
      "endsolid square\n";
  const TriangleMesh m = read_mesh(write_raw("square.stl", f));
  EXPECT_EQ(m.vertices.size(), 4u);
  ASSERT_EQ(m.triangles.size(), 2u);
  EXPECT_EQ(m.triangles[1], Eigen::Vector3i(0, 2, 3));
  EXPECT_DOUBLE_EQ(m.area(), 1.0);
}

TEST_F(MeshIo, BinaryStlWhoseHeaderSaysSolidIsStillBinary) {
  std::string f = "solid exported by a CAD tool";
  f.resize(80, ' ');
  append_little_endian(f, std::uint32_t(1));
  for (float v : {0.f, 0.f, 1.f, 0.f, 0.f, 0.f, 2.f, 0.f, 0.f, 0.f, 2.f, 0.f})
    append_little_endian(f, v);
  append_little_endian(f, std::uint16_t(0));
  const TriangleMesh m = read_mesh(write_raw("cad.stl", f));
  ASSERT_EQ(m.triangles.size(), 1u);
  EXPECT_DOUBLE_EQ(m.area(), 2.0);
}

TEST_F(MeshIo, ReadsObjPolygonsKeepingUnusedVertices) {
  const std::string f =
      "# quad, triangle with texture/normal indices, one unused vertex\n"
      "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nv 5 5 5\nvt 0 0\nvn 0 0 1\n"
      "f 1 2 3 4\nf 1/1/1 3/1/1 -1/1/1\n";
  const TriangleMesh m = read_mesh(write_raw("quad.obj", f));
  EXPECT_EQ(m.vertices.size(), 5u);
  const std::vector<Eigen::Vector3i> expected = {{0, 1, 2}, {0, 2, 3}, {0, 2, 4}};
  EXPECT_EQ(m.triangles, expected);  // -1 is the last vertex defined so far (OBJ relative index)
}

TEST(MeshIoShared, ReadsStanfordBunnyWithUnreferencedVertices) {
  INSPECT3D_REQUIRE_SHARED(file, "meshes/stanford-bunny.obj");
  const TriangleMesh m = read_mesh(file);
  EXPECT_EQ(m.vertices.size(), 35947u);
  EXPECT_EQ(m.triangles.size(), 69451u);
  std::vector<bool> used(m.vertices.size(), false);
  for (const auto& t : m.triangles)
    for (int k = 0; k < 3; ++k) used[t[k]] = true;
  EXPECT_EQ(std::count(used.begin(), used.end(), false), 1113);  // README section 4
  // README bounds, printed to 3 decimals.
  const Eigen::AlignedBox3f box = m.bounds();
  const Eigen::Vector3f lo(-0.095f, 0.033f, -0.062f), hi(0.061f, 0.187f, 0.059f);
  for (int k = 0; k < 3; ++k) {
    EXPECT_NEAR(box.min()[k], lo[k], 6e-4f);
    EXPECT_NEAR(box.max()[k], hi[k], 6e-4f);
  }
}

TEST(MeshIoShared, ReadsClosedCadMeshesWithTheirTopology) {
  INSPECT3D_REQUIRE_SHARED(fandisk_file, "meshes/fandisk.obj");
  INSPECT3D_REQUIRE_SHARED(rocker_file, "meshes/rocker-arm.obj");
  // README: fandisk is closed genus 0 (Euler characteristic 2), the rocker arm genus 1 (0).
  const std::vector<std::tuple<std::filesystem::path, size_t, size_t, long>> meshes = {
      {fandisk_file, 6475, 12946, 2}, {rocker_file, 10044, 20088, 0}};
  for (const auto& [file, nv, nf, euler] : meshes) {
    const TriangleMesh m = read_mesh(file);
    EXPECT_EQ(m.vertices.size(), nv);
    EXPECT_EQ(m.triangles.size(), nf);
    const auto [edges, closed] = edge_census(m);
    EXPECT_TRUE(closed) << file;
    EXPECT_EQ(static_cast<long>(nv) - static_cast<long>(edges) + static_cast<long>(nf), euler);
  }
}

// ---- Bad input ----

TEST_F(MeshIo, RejectsMissingFilesAndUnknownFormats) {
  for (const char* name : {"none.obj", "none.stl", "none.ply"}) {
    const auto p = path(name);
    expect_input_error([&] { (void)read_mesh(p); }, p, "no such file");
  }
  const auto off = write_raw("mesh.off", "OFF\n0 0 0\n");
  expect_input_error([&] { (void)read_mesh(off); }, off, "unknown mesh format '.off'");
  const auto obj = path("out.obj");
  expect_input_error([&] { write_mesh(obj, unit_cube()); }, obj, "cannot write mesh format");
  TriangleMesh broken = unit_cube();
  broken.triangles[3][1] = 8;
  const auto stl = path("broken.stl");
  expect_input_error([&] { write_mesh(stl, broken); }, stl, "triangle 3");
  EXPECT_FALSE(std::filesystem::exists(stl));
}

TEST_F(MeshIo, RejectsMalformedStl) {
  write_mesh(path("cube.stl"), unit_cube());
  std::ifstream in(path("cube.stl"), std::ios::binary);
  std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  const auto cut = write_raw("cut.stl", bytes.substr(0, bytes.size() - 20));
  expect_input_error([&] { (void)read_mesh(cut); }, cut, "12 binary facets need 684 bytes");
  const auto tiny = write_raw("tiny.stl", "abc");
  expect_input_error([&] { (void)read_mesh(tiny); }, tiny, "too short");
  const std::vector<std::pair<std::string, std::string>> cases = {
      {"solid s\nfacet normal 0 0 1\nouter loop\nvertex 0 0 zero\n", "line 4: bad vertex"},
      {"solid s\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\nvertex 1 0 0\nendloop\n",
       "line 6: loop with 2 vertices"},
      {"solid s\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\nvertex 1 0 0\n", "unterminated"},
      {"solid s\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\nvortex 1 0 0\n",
       "line 5: unknown STL keyword 'vortex'"},
  };
  for (size_t i = 0; i < cases.size(); ++i) {
    const auto p = write_raw("bad" + std::to_string(i) + ".stl", cases[i].first);
    expect_input_error([&] { (void)read_mesh(p); }, p, cases[i].second);
  }
}

TEST_F(MeshIo, RejectsObjFaceIndicesOutsideTheVertices) {
  const auto p = write_raw("bad.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 9\n");
  expect_input_error([&] { (void)read_mesh(p); }, p, "vertex index 9 outside the 3 vertices");
}

// fuzz_obj found `vw o 9e9` (fuzz/findings/README.md): tinyobjloader casts a "vw" (skin weight)
// joint id of 9e9 to int (UB; the ASan/UBSan build aborts). Skin weights are not used, so such
// lines are skipped and the rest of the file reads normally, also with CRLF line ends.
TEST_F(MeshIo, ObjSkinWeightLinesAreSkipped) {
  const auto p = write_raw("vw.obj",
                           "vw o 9e9\nv 0 0 0\nv 1 0 0\r\n\t vw 1 9e9 1\nv 0 1 0\nf 1 2 3\n"
                           "vwx 1\n# old Mac line end\r\tvw a 9e9\n  \t");
  const TriangleMesh m = read_mesh(p);
  EXPECT_EQ(m.vertices.size(), 3u);
  const std::vector<Eigen::Vector3i> expected = {{0, 1, 2}};
  EXPECT_EQ(m.triangles, expected);
}
