// MAT v5 reader: hand-packed files with known contents (exact values), the two real MAT files of
// shared/data (facts from its README), and truncated / corrupt / unsupported files, which must
// give InputError naming the file.
#include "inspect3d/core/mat_file.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <cstring>
#include <fstream>
#include <set>

#include "core/io_test_util.hpp"
#include "core/mat_pack.hpp"

using namespace inspect3d;

namespace {

using test::append;
using test::element;

std::string mat_header() { return test::mat_header("inspect3d mat_file_test"); }

// A small data element (payload of at most 4 bytes packed into the tag).
std::string small_element(std::uint32_t type, const std::string& payload) {
  std::string e;
  append<std::uint32_t>(e, static_cast<std::uint32_t>(payload.size() << 16) | type);
  e += payload;
  e.resize(8, '\0');
  return e;
}

// miMATRIX of class `mx` (6 double, 9 uint8, 4 char) with the real part given as an element.
std::string matrix(std::uint32_t mx, std::uint32_t flags, const std::vector<std::int32_t>& dims,
                   const std::string& name, const std::string& real_part) {
  std::string f, d;
  append<std::uint32_t>(f, mx | flags);
  append<std::uint32_t>(f, 0);
  for (std::int32_t x : dims) append(d, x);
  const std::string name_el = name.size() <= 4 ? small_element(1, name) : element(1, name);
  return element(14, element(6, f) + element(5, d) + name_el + real_part);
}

template <typename T>
std::string values(const std::vector<T>& v) {
  std::string s;
  for (T x : v) append(s, x);
  return s;
}

struct SmallFile {
  std::string bytes;
  std::set<size_t> boundaries;  ///< offsets where a prefix is a complete, shorter file
};

// A: 2x3 double stored as miDOUBLE; B: 1x1 double stored as a small miUINT8 (as MATLAB does for
// small integers); flags: 2x2 logical uint8.
SmallFile small_file() {
  SmallFile f;
  f.bytes = mat_header();
  f.boundaries.insert(f.bytes.size());
  f.bytes += matrix(6, 0, {2, 3}, "A", element(9, values<double>({1.5, -2, NAN, 4, 5e300, 6})));
  f.boundaries.insert(f.bytes.size());
  f.bytes += matrix(6, 0, {1, 1}, "B", small_element(2, std::string(1, char(200))));
  f.boundaries.insert(f.bytes.size());
  f.bytes += matrix(9, 0x200, {2, 2}, "flags", element(2, std::string("\0\1\1\0", 4)));
  f.boundaries.insert(f.bytes.size());
  return f;
}

class MatFileTest : public test::ScratchDir {};

}  // namespace

TEST_F(MatFileTest, ReadsHandPackedDoubleAndUint8ArraysExactly) {
  const auto p = write_raw("small.mat", small_file().bytes);
  const MatFile m = read_mat_file(p);
  ASSERT_EQ(m.arrays.size(), 3u);
  const MatArray& a = m.at("A");
  EXPECT_EQ(a.type, MatClass::Double);
  EXPECT_EQ(a.dims, (std::vector<size_t>{2, 3}));
  ASSERT_EQ(a.doubles.size(), 6u);
  EXPECT_EQ(a.doubles[a.index(0, 0)], 1.5);
  EXPECT_EQ(a.doubles[a.index(1, 0)], -2.0);
  EXPECT_TRUE(std::isnan(a.doubles[a.index(0, 1)]));
  EXPECT_EQ(a.doubles[a.index(0, 2)], 5e300);
  EXPECT_EQ(a.doubles[a.index(1, 2)], 6.0);  // column-major: (1, 2) is the last element
  const MatArray& b = m.at("B");
  ASSERT_EQ(b.doubles.size(), 1u);
  EXPECT_EQ(b.doubles[0], 200.0);
  const MatArray& f = m.at("flags");
  EXPECT_EQ(f.type, MatClass::UInt8);
  EXPECT_TRUE(f.logical);
  EXPECT_EQ(f.uint8s, (std::vector<std::uint8_t>{0, 1, 1, 0}));
  EXPECT_EQ(m.header_text, "MATLAB 5.0 MAT-file, written by inspect3d mat_file_test");

  const MatFile only_b = read_mat_file(p, {"B"});
  ASSERT_EQ(only_b.arrays.size(), 1u);
  EXPECT_EQ(only_b.arrays[0].name, "B");
  test::expect_input_error([&] { (void)only_b.at("A"); }, p, "no such variable");
}

TEST_F(MatFileTest, EveryCutInsideAnElementIsRejectedNamingTheFile) {
  const SmallFile f = small_file();
  for (size_t len = 0; len < f.bytes.size(); ++len) {
    if (f.boundaries.count(len)) continue;  // a shorter but complete file
    const auto p = write_raw("cut.mat", f.bytes.substr(0, len));
    test::expect_input_error([&] { (void)read_mat_file(p); }, p, "");
  }
}

TEST_F(MatFileTest, UnsupportedClassesAndLayoutsAreRejected) {
  const auto chr =
      write_raw("char.mat", mat_header() + matrix(4, 0, {1, 2}, "txt", element(16, "hi")));
  test::expect_input_error([&] { (void)read_mat_file(chr); }, chr, "char arrays are not supported");
  const auto cplx = write_raw(
      "complex.mat", mat_header() + matrix(6, 0x800, {1, 1}, "z", element(9, values<double>({1}))));
  test::expect_input_error([&] { (void)read_mat_file(cplx); }, cplx, "complex");
  const auto size = write_raw(
      "size.mat", mat_header() + matrix(6, 0, {2, 2}, "s", element(9, values<double>({1, 2}))));
  test::expect_input_error([&] { (void)read_mat_file(size); }, size, "for 4 elements");
  std::string big = mat_header();
  big.replace(126, 2, "MI");
  const auto be = write_raw("be.mat", big);
  test::expect_input_error([&] { (void)read_mat_file(be); }, be, "big-endian");
  const auto text = write_raw("text.mat", std::string(200, 'x'));
  test::expect_input_error([&] { (void)read_mat_file(text); }, text, "not a MATLAB");
}

// README sec. 2: pointCloud.mat holds xyz (1352x1688x3 double, NaN = no point) and c (uint8);
// 93,876 valid points with z from 308 to 553 mm. Both are miCOMPRESSED (zlib) elements.
TEST(MatFileReal, SlstudioPointCloudHasTheDocumentedPoints) {
  INSPECT3D_REQUIRE_SHARED(path, "structured-light/slstudio/skull_gray/pointCloud.mat");
  const MatFile m = read_mat_file(path);
  const MatArray& xyz = m.at("xyz");
  ASSERT_EQ(xyz.dims, (std::vector<size_t>{1352, 1688, 3}));
  size_t valid = 0;
  double zmin = INFINITY, zmax = -INFINITY;
  for (size_t i = 0; i < 1352 * 1688; ++i) {
    const double z = xyz.doubles[2 * 1352 * 1688 + i];
    if (std::isnan(z)) continue;
    ++valid, zmin = std::min(zmin, z), zmax = std::max(zmax, z);
  }
  EXPECT_EQ(valid, 93876u);
  EXPECT_NEAR(zmin, 308.0, 0.5);  // README rounds to mm
  EXPECT_NEAR(zmax, 553.0, 0.5);
  const MatArray& c = m.at("c");
  EXPECT_EQ(c.type, MatClass::UInt8);
  EXPECT_EQ(c.dims, (std::vector<size_t>{1352, 1688}));
}

// The thermography cube also holds a char array: reading everything names it; asking for the
// numeric variables skips it. "c" is a double stored as a small miUINT8 element (value 5).
TEST(MatFileReal, ThermographyCubeNumericVariablesAreRead) {
  INSPECT3D_REQUIRE_SHARED(path, "thermography/pmma_step_heating/sample32x32.mat");
  test::expect_input_error([&] { (void)read_mat_file(path); }, path, "variable 'b'");
  const MatFile m = read_mat_file(path, {"a", "c"});
  EXPECT_EQ(m.at("a").dims, (std::vector<size_t>{32, 96, 250}));
  ASSERT_EQ(m.at("c").doubles.size(), 1u);
  EXPECT_EQ(m.at("c").doubles[0], 5.0);
}

TEST_F(MatFileTest, TruncatedAndCorruptCopiesOfTheRealFileAreRejected) {
  INSPECT3D_REQUIRE_SHARED(path, "structured-light/slstudio/skull_gray/pointCloud.mat");
  std::ifstream in(path, std::ios::binary);
  const std::string bytes{std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
  ASSERT_GT(bytes.size(), 1000000u);
  const auto half = write_raw("half.mat", bytes.substr(0, bytes.size() / 2));
  test::expect_input_error([&] { (void)read_mat_file(half); }, half, "truncated");
  const auto header_only = write_raw("header.mat", bytes.substr(0, 100));
  test::expect_input_error([&] { (void)read_mat_file(header_only); }, header_only, "truncated");
  std::string damaged = bytes;
  for (size_t i = 0; i < 64; ++i) damaged[bytes.size() / 2 + 997 * i] ^= 0x5a;
  const auto corrupt = write_raw("corrupt.mat", damaged);
  test::expect_input_error([&] { (void)read_mat_file(corrupt); }, corrupt, "corrupt");
}
