// inspect3d experiment vdi2634 --quick: the rig calibrated from simulated checkerboard and
// ChArUco captures, then VDI/VDE 2634-2 figures (P_F, P_S, SD, F) of artefacts rendered with the
// true rig and reconstructed with the calibrated and the exact rig, camera-projector and
// binocular. The bounds are set by what noise alone gives, so a broken calibration, a wrong
// frame or scale, or a broken fit fails them.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include "apps/experiment_cli.hpp"

namespace {

using inspect3d::test::number;
using nlohmann::json;

const json& quick_run() {
  static const json result = [] {
    const inspect3d::test::ExperimentRun r =
        inspect3d::test::run_quick_experiment("vdi2634", "--seed 1");
    EXPECT_EQ(r.exit_code, 0) << r.err;
    return r.exit_code == 0 ? r.result : json::object();
  }();
  return result;
}

TEST(ExperimentVdi2634, CalibrationsRecoverTheTrueRig) {
  const json& j = quick_run();
  ASSERT_TRUE(j.contains("calibrations"));
  for (const char* board : {"checkerboard", "charuco"}) {
    SCOPED_TRACE(board);
    const json& c = j.at("calibrations").at(board);
    // 6 checkerboard poses (ChArUco: + 2 partly outside the view), one of which camera 1 may
    // miss at its 40 deg view; fewer means corner detection broke.
    EXPECT_GE(c.at("used_poses").get<int>(), 6);
    // ~0.05-0.2 px corner noise over >= 6 x 63 corners: f to ~0.1 % (1.8 px of 1838 px at
    // 640 x 480); 10 px (0.5 %) and 0.5 mm (camera 1 sits 136 mm away, 0.3 mm seen on ChArUco)
    // are far above that and far below a wrong model or unit.
    for (const char* dev : {"cam0", "cam1", "projector"}) {
      EXPECT_LT(std::abs(number(c, std::string("/") + dev + "/fx_error_px")), 10.0) << dev;
      EXPECT_LT(number(c, std::string("/") + dev + "/rms_px"), 0.5) << dev;
    }
    EXPECT_LT(number(c, "/projector_from_cam0/translation_error_um"), 500.0);
    EXPECT_LT(number(c, "/cam1_from_cam0/translation_error_um"), 2000.0);
    EXPECT_LT(number(c, "/cam1_from_cam0/rotation_error_deg"), 0.3);
  }
}

TEST(ExperimentVdi2634, SizesAndSpacingsAreRightWithEveryRig) {
  const json& j = quick_run();
  ASSERT_TRUE(j.contains("camera_projector"));
  for (const char* mode : {"camera_projector", "binocular"})
    for (const char* rig : {"exact", "checkerboard", "charuco"}) {
      SCOPED_TRACE(std::string(mode) + " " + rig);
      const json& f = j.at(mode).at(rig);
      // A sphere fitted to > 5000 points of ~20-40 um noise has its centre and radius to ~1 um:
      // with the exact rig SD and P_S stay within a few um (seen < 1 um and < 5 um; P_S of the
      // binocular pair carries the matcher's small bias). A calibration good to ~0.1 % in scale
      // moves a 25 mm spacing by up to ~25 um; the quick run's 6 poses at 640 x 480 give
      // SD <= 7 um and P_S <= 15 um (ChArUco, camera 1's focal length 3-4 px off), so 15 and 25.
      const bool exact = std::string(rig) == "exact";
      EXPECT_LT(number(f, "/sphere_spacing_max_abs_um"), exact ? 3.0 : 15.0);
      EXPECT_LT(number(f, "/probing_size_max_abs_um"), exact ? 10.0 : 25.0);
      for (const auto& n : f.at("probe_points")) EXPECT_GT(n.get<double>(), 5000.0);
    }
}

TEST(ExperimentVdi2634, FormAndFlatnessOfCalibratedRigsStayNearTheExactRig) {
  const json& j = quick_run();
  ASSERT_TRUE(j.contains("camera_projector"));
  for (const char* mode : {"camera_projector", "binocular"}) {
    const json& exact = j.at(mode).at("exact");
    // The noise floor: ranges of residuals over >= 10^4 points of 10-40 um noise are several
    // tens to a few hundred um; a wrong triangulation (e.g. a wrong baseline) bends the shapes
    // and adds to them. Noise alone leaves the ranges of the three rigs within a few percent of
    // each other (same frames); the goal is 2x, the test asks 1.5x.
    const double pf = number(exact, "/probing_form_um"), fl = number(exact, "/flatness_um");
    EXPECT_GT(pf, 5.0) << mode;
    EXPECT_LT(pf, 400.0) << mode;
    EXPECT_LT(fl, 400.0) << mode;
    for (const char* rig : {"checkerboard", "charuco"}) {
      SCOPED_TRACE(std::string(mode) + " " + rig);
      const json& f = j.at(mode).at(rig);
      EXPECT_LT(number(f, "/probing_form_um"), 1.5 * pf);
      EXPECT_LT(number(f, "/flatness_um"), 1.5 * fl);
    }
  }
}

TEST(ExperimentVdi2634, PlaneStepsWithCalibratedRigs) {
  const json& j = quick_run();
  ASSERT_TRUE(j.contains("plane_steps_camera_projector"));
  const json& s = j.at("plane_steps_camera_projector");
  EXPECT_NEAR(number(s, "/truth_step_along_normal_mm"), 0.1, 1e-3);
  for (const char* rig : {"exact", "checkerboard", "charuco"}) {
    SCOPED_TRACE(rig);
    // As experiments_test's plane_steps bound: each plane averages > 10^4 points, so its offset
    // is good to well under 1 um; a calibration 0.1 % off in scale moves a 0.1 mm step by 0.1 um.
    EXPECT_EQ(s.at(rig).at("measured_steps"), 2);
    EXPECT_LT(number(s.at(rig), "/max_abs_error_um"), 5.0);
  }
}

}  // namespace
