// The real-data experiments (statue_real, slstudio_skull) run end to end through the CLI with
// --quick and their figures are checked against independent references: OpenCV's own Gray-code
// decoder for the statue, SLStudio's own point cloud for the skull. Skipped without shared data.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <stdexcept>
#include <string>

#include "apps/experiment_cli.hpp"

namespace fs = std::filesystem;
using nlohmann::json;
using CliRun = inspect3d::test::ExperimentRun;

namespace {

bool shared_file_exists(const std::string& relative) {
  return fs::exists(fs::path(INSPECT3D_SHARED_DATA) / relative);
}

// Runs `inspect3d experiment NAME --quick --json` from the repo root (where data/real is).
CliRun run_quick(const std::string& name) {
  return inspect3d::test::run_quick_experiment(
      name, std::string("--shared-data '") + INSPECT3D_SHARED_DATA + "'", INSPECT3D_SOURCE_DIR);
}

const json& variant(const json& result, const std::string& name) {
  for (const json& v : result.at("variants"))
    if (v.at("name") == name) return v;
  throw std::runtime_error("no variant " + name);
}

}  // namespace

// OpenCV's decoder is the oracle: with its thresholds (|I - I_inv| >= 5 per bit, white - black >
// 40) our decode must accept exactly the same pixels and find exactly the same (up, vp), as in
// tests/sl/real_gray_decode_test.cpp (here both cameras, through the experiment).
TEST(RealExperiments, StatueDecodeEqualsOpenCvOnBothCameras) {
  if (!shared_file_exists("structured-light/statue/statue_front_side/pattern_cam2_im44.jpg"))
    GTEST_SKIP() << "statue data not available";
  const CliRun r = run_quick("statue_real");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const json& cams = r.result.at("cameras");
  ASSERT_EQ(cams.size(), 2u);
  for (const json& c : cams) {
    SCOPED_TRACE(c.at("camera").get<std::string>());
    const json& a = c.at("agreement_opencv_thresholds");
    EXPECT_EQ(a.at("only_ours"), 0);
    EXPECT_EQ(a.at("only_opencv"), 0);
    EXPECT_EQ(a.at("both_valid_differ_up_vp"), 0);
    // README sec. 1: about 0.95 and 1.03 Mpx valid per camera; --quick samples a quarter.
    EXPECT_GT(a.at("both_valid").get<double>(), 0.2e6);
    EXPECT_EQ(c.at("opencv_sample_step_px"), 2);
    // Our default mask (white - black >= 5 DN) is looser than OpenCV's 40 DN.
    EXPECT_GE(c.at("ours_default_valid").get<double>(),
              c.at("ours_opencv_thresholds_valid").get<double>());
  }
}

// SLStudio's cloud (README sec. 2: 93,876 points, z 308..553 mm). The README's own decode +
// ray-plane triangulation with SLStudio's model reproduced it to a nearest-point distance of
// median 0.15 mm, 90 % < 0.28 mm, 99 % < 3.4 mm. Our "slstudio_all_bits" variant decodes like
// SLStudio (mask on - off > 20 DN, every bit read as is, no projector distortion) except for the
// unprojected LSB: SLStudio carries bit 1 into bit 0, i.e. +-0.5 projector px about the pair
// centre that we report, which puts SLStudio's points ~0.24 mm along the ray off the surface we
// measure at 450 mm (z^2 / (f_p b) = 450^2 / (2602 * 164.5) mm/px times 0.5 px). A correct decode
// is then at most that far from them (less where the surface is oblique): median < 0.25 mm. The
// tails get the README's figures plus 0.1 mm (p90) and 1.5 mm (p99: edges, stray points).
// Measured: 0.19 / 0.24 / 3.6 mm.
TEST(RealExperiments, SlstudioSkullReproducesSlstudiosPointCloud) {
  if (!shared_file_exists("structured-light/slstudio/skull_gray/pointCloud.mat"))
    GTEST_SKIP() << "SLStudio data not available";
  const CliRun r = run_quick("slstudio_skull");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const json& ref = r.result.at("slstudio");
  EXPECT_EQ(ref.at("points"), 93876);
  EXPECT_NEAR(ref.at("z_min_mm").get<double>(), 308.0, 0.5);
  EXPECT_NEAR(ref.at("z_max_mm").get<double>(), 553.0, 0.5);

  const json& v = variant(r.result, "slstudio_all_bits");
  const json& from_ref = v.at("slstudio_to_ours");
  EXPECT_EQ(from_ref.at("n"), 93876);
  EXPECT_LT(from_ref.at("median_distance_mm").get<double>(), 0.25);
  EXPECT_LT(from_ref.at("p90_distance_mm").get<double>(), 0.28 + 0.1);
  EXPECT_LT(from_ref.at("p99_distance_mm").get<double>(), 3.4 + 1.5);
  // Without weak-bit rejection every pixel of SLStudio's mask decodes: 397,137 pixels have
  // on - off > 20 (counted on frameSeq_00/01 with OpenCV + numpy), and all triangulate.
  EXPECT_EQ(v.at("cloud").at("points"), 397137);
  EXPECT_NEAR(v.at("cloud").at("z_min_mm").get<double>(), 308.0, 2.0);

  // Our defaults (weak bits rejected, projector distortion used) stay as close in the median:
  // the rejected pixels are dim ones; with and without projector distortion the medians differ
  // by < 0.01 mm (measured), so the allowance is the same; p90 gets more for the dim areas.
  const json& def = variant(r.result, "default").at("slstudio_to_ours");
  EXPECT_LT(def.at("median_distance_mm").get<double>(), 0.25);
  EXPECT_LT(def.at("p90_distance_mm").get<double>(), 0.28 + 0.2);
}
