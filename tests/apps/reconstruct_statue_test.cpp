// `inspect3d reconstruct data/real/statue`: the real 2-camera Gray-code set with an uncalibrated
// projector, triangulated camera-camera by matching decoded projector cells (sl/code_match.hpp).
// Skipped without the shared data (shared/data/README.md section 1).
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "apps/cli_run.hpp"
#include "inspect3d/core/ply.hpp"

namespace fs = std::filesystem;
using namespace inspect3d;

// Bounds: at most one point per projector cell both cameras decode (README: x 76..1279, y 0..799,
// i.e. 1204 x 800 = 963k cells); each camera decodes ~1 Mpx at roughly one camera pixel per
// projector pixel, so ~0.6 M distinct cells per camera, and with the README's median epipolar
// distance of 7.6 px most common cells pass the 20 px default: more than 300k points. Depths:
// README 1.9-2.8 m (world = pattern_cam2's frame), given 0.1 m of slack for the approximate
// calibration; the wrong (unswapped) assignment gives 2.8-11 m. Median residual: the README's 7.6
// px (2x2 blocks, its own definition of the distance) within 5..12 px; the wrong assignment
// gives 74 px. Measured: 483260 points, z 1894-2830 mm, median 8.2 px, p90 17.3 px.
TEST(ReconstructStatue, CameraCameraPointCountAndDepths) {
  const fs::path frame = fs::path(INSPECT3D_SHARED_DATA) /
                         "structured-light/statue/statue_front_side/pattern_cam2_im44.jpg";
  if (!fs::exists(frame)) GTEST_SKIP() << "statue data not available";
  const fs::path dir =
      fs::temp_directory_path() / ("inspect3d_reconstruct_statue_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  const fs::path ply = dir / "statue.ply";
  const test::CliRun r = test::run_cli("reconstruct data/real/statue -o '" + ply.string() + "'",
                                       dir, INSPECT3D_SOURCE_DIR);
  const std::string text = r.out + r.err;
  ASSERT_EQ(r.exit_code, 0) << text;
  const PointCloud cloud = read_ply(ply).cloud;
  fs::remove_all(dir);
  EXPECT_GT(cloud.count_valid(), 300000u) << text;
  EXPECT_LT(cloud.count_valid(), 963200u) << text;
  for (const char* field : {"texture", "uncertainty", "epipolar_px", "gap_mm"})
    EXPECT_TRUE(cloud.scalar(field)) << field;
  EXPECT_TRUE(cloud.has_colors());
  float zmin = 1e9f, zmax = -1e9f;
  for (size_t i = 0; i < cloud.size(); ++i) {
    if (!cloud.is_valid(i)) continue;
    zmin = std::min(zmin, cloud.positions[i].z());
    zmax = std::max(zmax, cloud.positions[i].z());
  }
  EXPECT_GT(zmin, 1800.0f);
  EXPECT_LT(zmax, 3000.0f);
  // "epipolar residual median M px": the CLI's summary line.
  const size_t at = text.find("epipolar residual median ");
  ASSERT_NE(at, std::string::npos) << text;
  const double median = std::stod(text.substr(at + 25));
  EXPECT_GT(median, 5.0);
  EXPECT_LT(median, 12.0);
}
