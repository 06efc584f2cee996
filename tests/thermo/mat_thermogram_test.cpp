// read_mat_thermogram on hand-packed MAT v5 files: the cube's orientation (rows -> y, cols -> x,
// pages -> frames, column-major), the time axis k / c, and bad files (NaN, wrong dims, frame
// count, missing variables) as InputErrors naming the file and the variable.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>

#include "core/mat_pack.hpp"
#include "inspect3d/core/error.hpp"
#include "inspect3d/thermo/thermogram_io.hpp"

namespace fs = std::filesystem;
using namespace inspect3d;
using namespace inspect3d::thermo;

namespace {

using test::double_matrix;

std::string header() { return test::mat_header("inspect3d mat_thermogram_test"); }

/// a = rows x cols x frames with a(r, c, k) = 100 r + 10 c + k, then c (rate) and d (frames).
fs::path write_cube(const std::string& name, int rows, int cols, int frames, double rate,
                    double frame_count, bool with_rate = true, double poison = 0.0) {
  std::vector<double> a;
  for (int k = 0; k < frames; ++k)
    for (int c = 0; c < cols; ++c)
      for (int r = 0; r < rows; ++r) a.push_back(100.0 * r + 10.0 * c + k);  // column-major
  if (poison != 0.0) a[5] = poison;
  std::string bytes = header() + double_matrix({rows, cols, frames}, "a", a);
  if (with_rate) bytes += double_matrix({1, 1}, "c", {rate});
  bytes += double_matrix({1, 1}, "d", {frame_count});
  const fs::path p = fs::temp_directory_path() / ("inspect3d_thermo_" + name + ".mat");
  std::ofstream(p, std::ios::binary) << bytes;
  return p;
}

std::string error_of(const fs::path& p) {
  try {
    (void)read_mat_thermogram(p);
  } catch (const InputError& e) {
    return e.what();
  }
  return "no InputError";
}

}  // namespace

TEST(MatThermogramFile, CubeOrientationAndTimes) {
  const Thermogram t = read_mat_thermogram(write_cube("ok", 2, 3, 4, 5.0, 4));
  ASSERT_EQ(t.width, 3);   // cols
  ASSERT_EQ(t.height, 2);  // rows
  ASSERT_EQ(t.frames(), 4);
  for (int k = 0; k < 4; ++k)
    for (int y = 0; y < 2; ++y)
      for (int x = 0; x < 3; ++x) EXPECT_EQ(t.at(x, y, k), 100.0f * y + 10.0f * x + k);
  EXPECT_DOUBLE_EQ(t.times_s[0], 0.0);  // frame k at k / c, from 0
  EXPECT_DOUBLE_EQ(t.times_s[3], 0.6);
  EXPECT_EQ(t.excitation.kind, ExcitationKind::Step);
  EXPECT_DOUBLE_EQ(t.excitation.duration_s, 0.8);  // d / c
}

TEST(MatThermogramFile, BadFilesNameTheVariable) {
  const fs::path nan_file = write_cube("nan", 2, 3, 4, 5.0, 4, true, NAN);
  EXPECT_NE(error_of(nan_file).find("non-finite"), std::string::npos) << error_of(nan_file);
  EXPECT_NE(error_of(nan_file).find(nan_file.string()), std::string::npos);
  EXPECT_NE(error_of(write_cube("count", 2, 3, 4, 5.0, 5)).find(": d:"), std::string::npos);
  EXPECT_NE(error_of(write_cube("rate", 2, 3, 4, 0.0, 4)).find(": c:"), std::string::npos);
  EXPECT_NE(error_of(write_cube("norate", 2, 3, 4, 5.0, 4, false)).find("c"), std::string::npos);
  const std::string one_frame = error_of(write_cube("flat", 2, 3, 1, 5.0, 1));
  EXPECT_NE(one_frame.find("a"), std::string::npos) << one_frame;
  EXPECT_NE(one_frame, "no InputError");
}
