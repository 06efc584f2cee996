#include "inspect3d/core/ply.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <iterator>
#include <random>

#include "core/io_test_util.hpp"

using namespace inspect3d;
using inspect3d::test::append_big_endian;
using inspect3d::test::append_little_endian;
using inspect3d::test::expect_input_error;

namespace {

/// A cloud with every attribute, random values (fixed seed), including NaN in a scalar field.
PointCloud full_cloud(size_t n, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> u(-500.0f, 500.0f);
  PointCloud c;
  c.resize(n);
  c.normals.resize(n);
  c.colors.resize(n);
  c.valid.resize(n);
  c.add_scalar("intensity");
  c.add_scalar("deviation_mm");  // may move the first field: take references afterwards
  auto& intensity = *c.scalar("intensity");
  auto& deviation = *c.scalar("deviation_mm");
  for (size_t i = 0; i < n; ++i) {
    c.positions[i] = {u(rng), u(rng), u(rng) * 1e-3f};
    c.normals[i] = Eigen::Vector3f(u(rng), u(rng), u(rng)).normalized();
    c.colors[i] = {static_cast<std::uint8_t>(rng()), static_cast<std::uint8_t>(rng()),
                   static_cast<std::uint8_t>(rng())};
    c.valid[i] = rng() % 3 != 0;
  }
  for (size_t i = 0; i < n; ++i) intensity.values[i] = u(rng);
  for (size_t i = 0; i < n; ++i) deviation.values[i] = i % 7 == 0 ? NAN : u(rng) * 1e-4f;
  return c;
}

/// Bit-exact comparison: both encodings must reproduce every float (ASCII uses shortest
/// round-trip text), so no tolerance is needed; NaN compares equal to NaN.
void expect_same_float(float a, float b, const std::string& what) {
  if (std::isnan(a) && std::isnan(b)) return;
  EXPECT_EQ(a, b) << what;
}

void expect_same_cloud(const PointCloud& a, const PointCloud& b) {
  ASSERT_EQ(a.size(), b.size());
  EXPECT_EQ(a.width, b.width);
  EXPECT_EQ(a.height, b.height);
  ASSERT_EQ(a.normals.size(), b.normals.size());
  ASSERT_EQ(a.colors.size(), b.colors.size());
  EXPECT_EQ(a.valid, b.valid);
  ASSERT_EQ(a.scalars.size(), b.scalars.size());
  for (size_t i = 0; i < a.size(); ++i) {
    for (int k = 0; k < 3; ++k) {
      expect_same_float(a.positions[i][k], b.positions[i][k], "position " + std::to_string(i));
      if (a.has_normals()) expect_same_float(a.normals[i][k], b.normals[i][k], "normal");
    }
    if (a.has_colors()) {
      EXPECT_EQ(a.colors[i], b.colors[i]) << i;
    }
  }
  for (size_t k = 0; k < a.scalars.size(); ++k) {
    EXPECT_EQ(a.scalars[k].name, b.scalars[k].name);
    for (size_t i = 0; i < a.size(); ++i)
      expect_same_float(a.scalars[k].values[i], b.scalars[k].values[i], a.scalars[k].name);
  }
}

class Ply : public inspect3d::test::ScratchDir {};

}  // namespace

TEST_F(Ply, RoundTripsEveryAttributeInAllEncodings) {
  const PointCloud c = full_cloud(1000, 7);
  for (auto enc :
       {PlyEncoding::Ascii, PlyEncoding::BinaryLittleEndian, PlyEncoding::BinaryBigEndian}) {
    SCOPED_TRACE(static_cast<int>(enc));
    const auto p = path("cloud.ply");
    write_ply(p, c, enc);
    const PlyContents back = read_ply(p);
    expect_same_cloud(c, back.cloud);
    EXPECT_TRUE(back.triangles.empty());
  }
}

TEST_F(Ply, RoundTripsOrganizedCloudAndOmitsAbsentAttributes) {
  PointCloud c;
  c.resize_organized(5, 3);
  for (int y = 0; y < 3; ++y)
    for (int x = 0; x < 5; ++x) {
      const size_t i = static_cast<size_t>(y) * 5 + x;
      c.positions[i] = {static_cast<float>(x), static_cast<float>(y), 100.0f + x * y};
      c.valid[i] = (x + y) % 2;
    }
  PointCloud expected = c;  // invalid grid points are written (and read back) as NaN
  for (size_t i = 0; i < c.size(); ++i)
    if (!c.valid[i]) expected.positions[i].setConstant(NAN);
  for (auto enc : {PlyEncoding::Ascii, PlyEncoding::BinaryLittleEndian}) {
    write_ply(path("grid.ply"), c, enc);
    const PointCloud back = read_ply(path("grid.ply")).cloud;
    expect_same_cloud(expected, back);
    EXPECT_TRUE(back.organized());
    EXPECT_FALSE(back.has_normals());
    EXPECT_FALSE(back.has_colors());
    EXPECT_EQ(back.count_valid(), 7u);  // 15 cells, (x + y) odd in 7 of them
  }
  // Without a validity array, none is written or read back.
  PointCloud plain;
  plain.resize(3);
  write_ply(path("plain.ply"), plain);
  EXPECT_TRUE(read_ply(path("plain.ply")).cloud.valid.empty());
}

TEST_F(Ply, ReadsHandWrittenBigEndianWithMixedTypes) {
  std::string f =
      "ply\nformat binary_big_endian 1.0\ncomment hand made\nobj_info anything\n"
      "element vertex 3\nproperty double x\nproperty float y\nproperty int16 z\n"
      "property uchar red\nproperty uchar green\nproperty uchar blue\nproperty uint count\n"
      "element face 1\nproperty list uint8 uint32 vertex_indices\nend_header\n";
  for (int i = 0; i < 3; ++i) {
    append_big_endian(f, 1.5 + i);                 // x
    append_big_endian(f, -2.25f * i);              // y
    append_big_endian(f, std::int16_t(-300 + i));  // z
    f += static_cast<char>(10 + i);
    f += static_cast<char>(200);
    f += static_cast<char>(255 - i);
    append_big_endian(f, std::uint32_t(4000000000u + i));
  }
  f += static_cast<char>(3);
  for (std::uint32_t k : {2u, 0u, 1u}) append_big_endian(f, k);
  const PlyContents ply = read_ply(write_raw("be.ply", f));
  ASSERT_EQ(ply.cloud.size(), 3u);
  for (int i = 0; i < 3; ++i) {
    EXPECT_EQ(ply.cloud.positions[i], Eigen::Vector3f(1.5f + i, -2.25f * i, -300.0f + i));
    EXPECT_EQ(ply.cloud.colors[i],
              (std::array<std::uint8_t, 3>{std::uint8_t(10 + i), 200, std::uint8_t(255 - i)}));
  }
  const ScalarField* count = ply.cloud.scalar("count");
  ASSERT_NE(count, nullptr);
  EXPECT_EQ(count->values[2], 4000000002.0f);  // nearest float of the uint32 value
  ASSERT_EQ(ply.triangles.size(), 1u);
  EXPECT_EQ(ply.triangles[0], Eigen::Vector3i(2, 0, 1));
}

TEST_F(Ply, ReadsAllTypeNamesAndColorAliasesInAscii) {
  const std::string f =
      "ply\r\nformat ascii 1.0\r\nelement vertex 2\r\n"
      "property float32 x\r\nproperty float64 y\r\nproperty int8 z\r\n"
      "property char a\r\nproperty uchar b2\r\nproperty short c\r\nproperty ushort d\r\n"
      "property int e\r\nproperty uint f\r\nproperty int32 g\r\nproperty uint16 h\r\n"
      "property float diffuse_red\r\nproperty float diffuse_green\r\nproperty float "
      "diffuse_blue\r\nproperty uchar valid\r\nend_header\r\n"
      "1 2 3 -128 255 -32768 65535 -7 7 -1 1 1.0 0.5 0 1\r\n"
      "\r\n"
      "+4 5e-1 -3 127 0 32767 0 8 9 10 11 0 0.25 2.0 0\r\n";
  const PointCloud c = read_ply(write_raw("types.ply", f)).cloud;
  ASSERT_EQ(c.size(), 2u);
  EXPECT_EQ(c.positions[1], Eigen::Vector3f(4, 0.5f, -3));
  const std::vector<std::pair<std::string, float>> first = {
      {"a", -128}, {"b2", 255}, {"c", -32768}, {"d", 65535},
      {"e", -7},   {"f", 7},    {"g", -1},     {"h", 1}};
  for (const auto& [name, v] : first) {
    ASSERT_NE(c.scalar(name), nullptr) << name;
    EXPECT_EQ(c.scalar(name)->values[0], v) << name;
  }
  // Float colours are in [0, 1]: 0.5 * 255 = 127.5 rounds to 128; 2.0 saturates at 255.
  EXPECT_EQ(c.colors[0], (std::array<std::uint8_t, 3>{255, 128, 0}));
  EXPECT_EQ(c.colors[1], (std::array<std::uint8_t, 3>{0, 64, 255}));
  EXPECT_EQ(c.valid, (std::vector<std::uint8_t>{1, 0}));
  EXPECT_EQ(c.scalars.size(), 8u);  // the colours and validity are not scalar fields
}

TEST_F(Ply, FanTriangulatesPolygonsAndSkipsOtherElementsInBinary) {
  // Layout: a 'material' element with a list before the vertices, vertices with a list property,
  // faces with an extra list and a flag, then an 'edge' element. All must be stepped over.
  std::string f =
      "ply\nformat binary_little_endian 1.0\nelement material 2\nproperty list uchar float "
      "rgb\nproperty int id\nelement vertex 5\nproperty float x\nproperty float y\nproperty "
      "float z\nproperty list ushort short tags\nelement face 2\nproperty list uchar float "
      "texcoord\nproperty list int int vertex_index\nproperty uchar flags\nelement edge 1\n"
      "property int vertex1\nproperty int vertex2\nend_header\n";
  for (int m = 0; m < 2; ++m) {
    f += static_cast<char>(3);
    for (int k = 0; k < 3; ++k) append_little_endian(f, 0.1f * k);
    append_little_endian(f, std::int32_t(m));
  }
  for (int i = 0; i < 5; ++i) {
    for (int k = 0; k < 3; ++k) append_little_endian(f, float(10 * i + k));
    append_little_endian(f, std::uint16_t(i % 2));
    if (i % 2) append_little_endian(f, std::int16_t(-1));
  }
  auto face = [&](std::vector<std::int32_t> idx) {
    f += static_cast<char>(2);
    append_little_endian(f, 0.5f);
    append_little_endian(f, 0.25f);
    append_little_endian(f, std::int32_t(idx.size()));
    for (auto i : idx) append_little_endian(f, i);
    f += static_cast<char>(7);
  };
  face({0, 1, 2, 3, 4});  // pentagon -> 3 triangles (0,1,2) (0,2,3) (0,3,4)
  face({4, 3, 2});
  append_little_endian(f, std::int32_t(0));
  append_little_endian(f, std::int32_t(1));
  const PlyContents ply = read_ply(write_raw("skip.ply", f));
  ASSERT_EQ(ply.cloud.size(), 5u);
  EXPECT_EQ(ply.cloud.positions[4], Eigen::Vector3f(40, 41, 42));
  EXPECT_TRUE(ply.cloud.scalars.empty());  // list properties do not become scalar fields
  const std::vector<Eigen::Vector3i> expected = {{0, 1, 2}, {0, 2, 3}, {0, 3, 4}, {4, 3, 2}};
  EXPECT_EQ(ply.triangles, expected);
}

TEST_F(Ply, MeshRoundTripsInAllEncodings) {
  TriangleMesh m;
  m.vertices = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, 0, 1.25f}};
  m.triangles = {{0, 2, 1}, {0, 1, 3}, {0, 3, 2}, {1, 2, 3}};
  for (auto enc :
       {PlyEncoding::Ascii, PlyEncoding::BinaryLittleEndian, PlyEncoding::BinaryBigEndian}) {
    write_ply(path("tet.ply"), m, enc);
    const PlyContents back = read_ply(path("tet.ply"));
    EXPECT_EQ(back.cloud.positions, m.vertices);
    EXPECT_EQ(back.triangles, m.triangles);
  }
}

TEST(PlyShared, ReadsPclCube) {
  INSPECT3D_REQUIRE_SHARED(file, "clouds/pcl/cube.ply");
  const PlyContents ply = read_ply(file);
  ASSERT_EQ(ply.cloud.size(), 24u);
  ASSERT_EQ(ply.triangles.size(), 12u);
  // The cube is [-1, 1]^3: every coordinate is +-1, and each of the 6 faces of area 4 is split
  // into two triangles of area 2 (exact in float).
  for (const auto& p : ply.cloud.positions)
    for (int k = 0; k < 3; ++k) EXPECT_EQ(std::abs(p[k]), 1.0f);
  for (const auto& t : ply.triangles) {
    const auto& P = ply.cloud.positions;
    EXPECT_FLOAT_EQ(0.5f * (P[t[1]] - P[t[0]]).cross(P[t[2]] - P[t[0]]).norm(), 2.0f);
  }
}

TEST(PlyShared, ReadsSmallGicpScansWithIntensity) {
  INSPECT3D_REQUIRE_SHARED(source, "clouds/small_gicp/source.ply");
  INSPECT3D_REQUIRE_SHARED(target, "clouds/small_gicp/target.ply");
  const PointCloud s = read_ply(source).cloud;
  const PointCloud t = read_ply(target).cloud;
  EXPECT_EQ(s.size(), 69792u);
  EXPECT_EQ(t.size(), 69088u);
  // Extents: the README gives "about 42 x 58 x 12 m" for these scans, which is the source; the
  // target (42.36 x 83.60 x 13.75) was computed by a separate Python struct-unpack decoder. 1 %
  // covers the printed rounding and still catches a wrong type, stride or byte order.
  const std::vector<std::pair<const PointCloud*, Eigen::Vector3f>> spans = {
      {&s, {42.24f, 58.51f, 12.19f}}, {&t, {42.36f, 83.60f, 13.75f}}};
  for (const auto& [c, expected] : spans) {
    ASSERT_NE(c->scalar("scalar_intensity"), nullptr);
    EXPECT_EQ(c->scalars.size(), 1u);
    EXPECT_TRUE(c->valid.empty());
    Eigen::AlignedBox3f box;
    for (const auto& p : c->positions) box.extend(p);
    for (int k = 0; k < 3; ++k) EXPECT_NEAR(box.sizes()[k], expected[k], 0.01f * expected[k]);
  }
}

// ---- Bad input: every case must throw InputError naming the file and the problem. ----

namespace {
const std::string kAsciiTriangleHeader =
    "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\n"
    "property float z\nelement face 1\nproperty list uchar int vertex_indices\nend_header\n";
}  // namespace

TEST_F(Ply, RejectsMissingFileAndNonPly) {
  const auto missing = path("missing.ply");
  expect_input_error([&] { (void)read_ply(missing); }, missing, "no such file");
  const auto other = write_raw("other.ply", "solid cube\nfacet normal 0 0 1\n");
  expect_input_error([&] { (void)read_ply(other); }, other, "not a PLY file");
}

TEST_F(Ply, RejectsMalformedHeaders) {
  const std::vector<std::pair<std::string, std::string>> cases = {
      {"ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\n0\n", "end_header"},
      {"ply\nformat ascii 1.0\nelement vertex 1\nproperty float128 x\nend_header\n0\n",
       "unknown property type 'float128'"},
      {"ply\nformat binary_middle_endian 1.0\nend_header\n", "unknown format"},
      {"ply\nformat ascii 1.0\nelement vertex many\nend_header\n", "bad element count 'many'"},
      {"ply\nformat ascii 1.0\nproperty float x\nend_header\n", "property before any element"},
      {"ply\nformat ascii 1.0\nelement face 0\nproperty list float int vertex_indices\n"
       "end_header\n",
       "list count type must be an integer"},
      {"ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\nproperty float y\n"
       "end_header\n1 2\n",
       "lacks scalar properties x, y and z"},
      {"ply\nformat ascii 1.0\nobj_info inspect3d_grid 2 2\nelement vertex 3\nproperty float "
       "x\nproperty float y\nproperty float z\nend_header\n0 0 0\n0 0 0\n0 0 0\n",
       "inspect3d_grid 2 x 2 does not match the 3 vertices"},
  };
  for (size_t i = 0; i < cases.size(); ++i) {
    const auto p = write_raw("bad" + std::to_string(i) + ".ply", cases[i].first);
    expect_input_error([&] { (void)read_ply(p); }, p, cases[i].second);
  }
}

TEST_F(Ply, RejectsBogusCountsBeforeAllocating) {
  // 4e9 vertices of 12 bytes would be 48 GB; the header check must refuse it from the file size.
  const auto p = write_raw("huge.ply",
                           "ply\nformat binary_little_endian 1.0\nelement vertex 4000000000\n"
                           "property float x\nproperty float y\nproperty float z\nend_header\n"
                           "0123456789ab");
  expect_input_error([&] { (void)read_ply(p); }, p, "count 4000000000 does not fit");
}

TEST_F(Ply, RejectsTruncatedBinaryData) {
  std::string f =
      "ply\nformat binary_little_endian 1.0\nelement vertex 2\nproperty float x\nproperty float "
      "y\nproperty float z\nend_header\n";
  for (int k = 0; k < 5; ++k) append_little_endian(f, 1.0f);  // 5 of 6 floats
  const auto p = write_raw("short.ply", f);
  expect_input_error([&] { (void)read_ply(p); }, p, "element 'vertex' count 2 does not fit");

  // A face list that claims more indices than the file holds.
  std::string g =
      "ply\nformat binary_little_endian 1.0\nelement vertex 3\nproperty float x\nproperty float "
      "y\nproperty float z\nelement face 1\nproperty list uchar int vertex_indices\nend_header\n";
  for (int k = 0; k < 9; ++k) append_little_endian(g, 0.0f);
  g += static_cast<char>(200);
  append_little_endian(g, std::int32_t(0));
  const auto q = write_raw("short_face.ply", g);
  expect_input_error([&] { (void)read_ply(q); }, q, "list length 200");

  std::string h = g.substr(0, g.size() - 5);
  h += static_cast<char>(-1);  // char count type: -1
  const auto r = write_raw("negative.ply", [&] {
    std::string s = h;
    const auto at = s.find("list uchar int");
    s.replace(at, 14, "list char  int");
    return s;
  }());
  expect_input_error([&] { (void)read_ply(r); }, r, "negative list length");
}

TEST_F(Ply, RejectsBadAsciiData) {
  const std::vector<std::pair<std::string, std::string>> cases = {
      {kAsciiTriangleHeader + "0 0 0\n1 0 0\n0 1 0\n3 0 1 7\n", "face index 7"},
      {kAsciiTriangleHeader + "0 0 0\n1 0 zero\n0 1 0\n3 0 1 2\n",
       "line 11: non-numeric value 'zero' for z"},
      {kAsciiTriangleHeader + "0 0 0\n1 0\n0 1 0\n3 0 1 2\n", "missing value for property z"},
      {kAsciiTriangleHeader + "0 0 0 9\n1 0 0\n0 1 0\n3 0 1 2\n", "line 10: more values"},
      {kAsciiTriangleHeader + "0 0 0\n1 0 0\n", "data ends after 2 of 3 records"},
      {kAsciiTriangleHeader + "0 0 0\n1 0 0\n0 1 0\n-3 0 1 2\n", "bad list length"},
  };
  for (size_t i = 0; i < cases.size(); ++i) {
    const auto p = write_raw("bad_ascii" + std::to_string(i) + ".ply", cases[i].first);
    expect_input_error([&] { (void)read_ply(p); }, p, cases[i].second);
  }
}

TEST_F(Ply, RefusesToWriteUnreadableFilesOrIntoMissingDirectories) {
  PointCloud c;
  c.resize(2);
  c.add_scalar("has space");
  const auto p = path("bad_name.ply");
  expect_input_error([&] { write_ply(p, c); }, p, "scalar field 'has space'");
  EXPECT_FALSE(std::filesystem::exists(p));
  c.scalars[0].name = "x";  // would read back as a coordinate
  expect_input_error([&] { write_ply(p, c); }, p, "reserved");
  c.scalars.clear();
  const auto q = path("no_such_dir/out.ply");
  expect_input_error([&] { write_ply(q, c); }, q, "output directory does not exist");
}

// A cloud with an origin (PointCloud::origin) is written in world coordinates, as doubles, so
// other tools see where it really is and nothing of the float offsets is lost in the file.
TEST_F(Ply, CloudWithAnOriginIsWrittenInWorldCoordinates) {
  PointCloud c;
  c.origin = Eigen::Vector3d(1.0e7, -2.5e6, 125.0);
  c.positions = {{0.0f, 0.0f, 0.0f}, {0.001f, -0.002f, 0.5f}};
  c.width = 2;
  for (auto enc : {PlyEncoding::Ascii, PlyEncoding::BinaryLittleEndian}) {
    SCOPED_TRACE(static_cast<int>(enc));
    write_ply(path("far.ply"), c, enc);
    const std::string text = [&] {
      std::ifstream in(path("far.ply"), std::ios::binary);
      return std::string(std::istreambuf_iterator<char>(in), {});
    }();
    EXPECT_NE(text.find("property double x"), std::string::npos);
    const PointCloud back = read_ply(path("far.ply")).cloud;
    ASSERT_EQ(back.size(), 2u);
    // The reader keeps float positions: world values are exact to float precision at 1e7 mm.
    for (size_t i = 0; i < 2; ++i)
      for (int k = 0; k < 3; ++k)
        EXPECT_NEAR(back.origin[k] + back.positions[i][k], c.origin[k] + c.positions[i][k],
                    std::abs(c.origin[k]) * 1.2e-7 + 1e-6);
  }
}
