// Point cloud files by extension (core/cloud_io.hpp): each format round-trips what it can hold,
// organized clouds mark invalid points by NaN (PLY and PCD), text formats hold the valid points,
// and unknown extensions are refused before anything is written.
#include "inspect3d/core/cloud_io.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <iterator>
#include <random>

#include "core/io_test_util.hpp"
#include "inspect3d/core/pcd.hpp"
#include "inspect3d/core/ply.hpp"

using namespace inspect3d;
using inspect3d::test::expect_input_error;

namespace {

/// A 7x5 grid with every attribute a reconstruction has: a third of the pixels invalid (zero
/// positions, as the triangulation leaves them), a few NaN normals (isolated pixels) and an
/// uncertainty field. Fixed seed.
PointCloud organized_cloud() {
  std::mt19937 rng(11);
  std::uniform_real_distribution<float> u(-300.0f, 300.0f);
  PointCloud c;
  c.normals.resize(1);
  c.colors.resize(1);
  c.resize_organized(7, 5);
  auto& unc = c.add_scalar("uncertainty");
  for (size_t i = 0; i < c.size(); ++i) {
    c.valid[i] = i % 3 != 0;
    if (c.valid[i]) c.positions[i] = {u(rng), u(rng), u(rng)};
    c.normals[i] = i % 5 == 1 ? Eigen::Vector3f::Constant(NAN)
                              : Eigen::Vector3f(u(rng), u(rng), u(rng)).normalized();
    c.colors[i] = {static_cast<std::uint8_t>(rng()), static_cast<std::uint8_t>(rng()),
                   static_cast<std::uint8_t>(rng())};
    unc.values[i] = u(rng) * 1e-4f;
  }
  return c;
}

/// Bit-exact: binary formats store the floats, text formats their shortest round-trip text.
void expect_same(float a, float b, const std::string& what) {
  if (std::isnan(a) && std::isnan(b)) return;
  EXPECT_EQ(a, b) << what;
}

/// `back` holds the valid points of `c`, in order, with every attribute (text formats).
void expect_valid_points(const PointCloud& c, const PointCloud& back, bool attributes) {
  const PointCloud v = c.valid_points();
  ASSERT_EQ(back.size(), v.size());
  EXPECT_FALSE(back.organized());
  EXPECT_TRUE(back.valid.empty());
  EXPECT_EQ(back.has_normals(), attributes);
  EXPECT_EQ(back.has_colors(), attributes);
  for (size_t i = 0; i < v.size(); ++i)
    for (int k = 0; k < 3; ++k) {
      expect_same(back.positions[i][k], v.positions[i][k], "position");
      if (attributes) expect_same(back.normals[i][k], v.normals[i][k], "normal");
    }
  if (!attributes) return;
  EXPECT_EQ(back.colors, v.colors);
  ASSERT_TRUE(back.scalar("uncertainty"));
  for (size_t i = 0; i < v.size(); ++i)
    expect_same(back.scalar("uncertainty")->values[i], v.scalars[0].values[i], "uncertainty");
}

/// `back` is the grid of `c`: same validity, valid positions exact, invalid ones NaN, every
/// other attribute exact for every point.
void expect_same_grid(const PointCloud& c, const PointCloud& back) {
  ASSERT_EQ(back.size(), c.size());
  EXPECT_EQ(back.width, c.width);
  EXPECT_EQ(back.height, c.height);
  EXPECT_EQ(back.valid, c.valid);
  EXPECT_EQ(back.colors, c.colors);
  ASSERT_EQ(back.normals.size(), c.normals.size());
  ASSERT_TRUE(back.scalar("uncertainty"));
  for (size_t i = 0; i < c.size(); ++i) {
    if (c.valid[i])
      EXPECT_EQ(back.positions[i], c.positions[i]) << i;
    else
      EXPECT_FALSE(back.positions[i].allFinite()) << i;  // NaN, never (0, 0, 0)
    for (int k = 0; k < 3; ++k) expect_same(back.normals[i][k], c.normals[i][k], "normal");
    expect_same(back.scalar("uncertainty")->values[i], c.scalars[0].values[i], "uncertainty");
  }
}

std::string slurp(const std::filesystem::path& p) {
  std::ifstream in(p, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

class CloudIo : public inspect3d::test::ScratchDir {};

}  // namespace

TEST_F(CloudIo, PlyAndPcdRoundTripTheGridWithNaNForInvalidPoints) {
  const PointCloud c = organized_cloud();
  for (const char* name : {"a.ply", "b.PLY", "c.pcd"})
    for (bool ascii : {false, true}) {
      SCOPED_TRACE(std::string(name) + (ascii ? " ascii" : " binary"));
      write_cloud(path(name), c, {.ascii = ascii});
      expect_same_grid(c, read_cloud(path(name)));
    }
}

TEST_F(CloudIo, XyzAndCsvHoldTheValidPoints) {
  const PointCloud c = organized_cloud();
  write_cloud(path("c.xyz"), c);
  expect_valid_points(c, read_cloud(path("c.xyz")), false);
  write_cloud(path("c.csv"), c);
  expect_valid_points(c, read_cloud(path("c.csv")), true);
  std::ifstream csv(path("c.csv"));
  std::string header;
  std::getline(csv, header);
  EXPECT_EQ(header, "x,y,z,nx,ny,nz,red,green,blue,uncertainty");
}

// The headers other tools read: the grid, NaN for holes, PCL's field names.
TEST_F(CloudIo, HeadersNameTheGridAndTheFields) {
  const PointCloud c = organized_cloud();
  write_cloud(path("c.pcd"), c, {.ascii = true});
  const std::string pcd = slurp(path("c.pcd"));
  EXPECT_NE(pcd.find("FIELDS x y z normal_x normal_y normal_z rgb uncertainty\n"), pcd.npos);
  EXPECT_NE(pcd.find("WIDTH 7\nHEIGHT 5\n"), pcd.npos);
  EXPECT_NE(pcd.find("\nnan nan nan "), pcd.npos);  // point 0 is invalid
  write_cloud(path("c.ply"), c, {.ascii = true});
  const std::string ply = slurp(path("c.ply"));
  EXPECT_EQ(ply.find("valid"), ply.npos);
  EXPECT_NE(ply.find("end_header\nnan nan nan "), ply.npos);
}

// Unorganized clouds with flags (a model's points without a normal) keep their positions.
TEST_F(CloudIo, UnorganizedPlyKeepsFlaggedPositions) {
  PointCloud c;
  c.resize(3);
  c.positions = {{1, 2, 3}, {4, 5, 6}, {7, 8, 9}};
  c.valid = {1, 0, 1};
  write_cloud(path("u.ply"), c);
  const PointCloud back = read_cloud(path("u.ply"));
  EXPECT_EQ(back.valid, c.valid);
  EXPECT_EQ(back.positions, c.positions);
}

// Organized files written before NaN marked the holes: (0, 0, 0) and a `valid` property.
TEST_F(CloudIo, ReadsOldOrganizedPlyWithValidProperty) {
  const auto p = write_raw("old.ply",
                           "ply\nformat ascii 1.0\nobj_info inspect3d_grid 2 2\nelement vertex 4\n"
                           "property float x\nproperty float y\nproperty float z\n"
                           "property uchar valid\nproperty float uncertainty\nend_header\n"
                           "1 2 3 1 0.1\n0 0 0 0 0\n4 5 6 1 0.2\n0 0 0 0 0\n");
  const PointCloud c = read_cloud(p);
  EXPECT_TRUE(c.organized());
  EXPECT_EQ(c.valid, (std::vector<std::uint8_t>{1, 0, 1, 0}));
  EXPECT_EQ(c.positions[2], Eigen::Vector3f(4, 5, 6));
  ASSERT_TRUE(c.scalar("uncertainty"));
  EXPECT_EQ(c.scalars.size(), 1u);  // `valid` is not a scalar field
}

// World coordinates far from the origin: text and PCD keep them (in double) in world units.
TEST_F(CloudIo, CloudWithAnOriginIsWrittenInWorldCoordinates) {
  PointCloud c;
  c.resize(2);
  c.origin = {1e6, -2e6, 500.0};
  c.positions = {{0.25f, 0.5f, -0.125f}, {1.0f, 2.0f, 3.0f}};
  for (const char* name : {"w.xyz", "w.csv", "w.pcd", "w.ply"}) {
    write_cloud(path(name), c);
    const PointCloud back = read_cloud(path(name));
    ASSERT_EQ(back.size(), 2u) << name;
    // Read back as floats with a zero origin: 1e6 has a float step of 0.0625 mm.
    for (size_t i = 0; i < 2; ++i)
      EXPECT_LT(
          (back.positions[i].cast<double>() - (c.origin + c.positions[i].cast<double>())).norm(),
          0.07)
          << name;
  }
  EXPECT_EQ(slurp(path("w.xyz")), "1000000.25 -1999999.5 499.875\n1000001 -1999998 503\n");
}

TEST_F(CloudIo, UnknownExtensionIsRefusedBeforeWriting) {
  const PointCloud c = organized_cloud();
  for (const char* name : {"cloud.obj", "cloud", "cloud.ply.tmp"}) {
    expect_input_error([&] { write_cloud(path(name), c); }, path(name),
                       std::string("'") + std::filesystem::path(name).extension().string() + "'");
    EXPECT_FALSE(std::filesystem::exists(path(name)));
  }
  expect_input_error([&] { (void)read_cloud(path("x.las")); }, path("x.las"), "'.las'");
}

TEST_F(CloudIo, TextReadersNameTheBadLine) {
  const auto xyz = write_raw("a.xyz", "# from elsewhere\n1 2 3 255 0 0\n\n4 5\n");
  expect_input_error([&] { (void)read_cloud(xyz); }, xyz, "line 4");
  const auto ok = write_raw("b.xyz", "# comment\n1 2 3 255 0 0\n4 5 6\n");
  EXPECT_EQ(read_cloud(ok).size(), 2u);  // extra columns ignored
  const std::string h = "x,y,z,red,green,blue\n";
  const std::vector<std::pair<std::string, std::string>> bad{
      {"a,b,c\n1,2,3\n", "needs columns x, y and z"},
      {"x,y,x,z\n", "appears twice"},
      {h + "1,2,3,4,5,6\n1,2,3\n", "line 3"},
      {h + "1,2,3,4,5,300\n", "not an integer 0..255"},
      {h + "1,2,abc,4,5,6\n", "non-numeric value 'abc' for column z"}};
  for (const auto& [text, needle] : bad) {
    const auto p = write_raw("bad.csv", text);
    expect_input_error([&] { (void)read_cloud(p); }, p, needle);
  }
}

TEST_F(CloudIo, CsvRefusesScalarNamesThatWouldSplitTheHeader) {
  PointCloud c;
  c.resize(1);
  c.add_scalar("a,b");
  expect_input_error([&] { write_cloud(path("s.csv"), c); }, path("s.csv"), "'a,b'");
  c.scalars[0].name = "nx";
  expect_input_error([&] { write_cloud(path("s.csv"), c); }, path("s.csv"), "reserved");
}

// Damaged files of every format we write: the read succeeds or throws InputError, nothing else
// (no other exception, and under ASan/UBSan no memory error). Fixed seed.
TEST_F(CloudIo, DamagedFilesGiveInputErrorOrACloud) {
  const PointCloud c = organized_cloud();
  std::mt19937 rng(5);
  for (const char* name : {"d.csv", "d.xyz", "d.pcd", "d.ply"})
    for (bool ascii : {false, true}) {
      write_cloud(path(name), c, {.ascii = ascii});
      const std::string bytes = slurp(path(name));
      for (int trial = 0; trial < 300; ++trial) {
        std::string damaged = bytes;
        for (int k = 0; k < 1 + static_cast<int>(rng() % 4); ++k)
          damaged[rng() % damaged.size()] = static_cast<char>(rng());
        if (trial % 3 == 0) damaged.resize(rng() % damaged.size());  // and truncated
        const auto p = write_raw(name, damaged);
        try {
          (void)read_cloud(p);
        } catch (const InputError&) {
        }
      }
    }
}
