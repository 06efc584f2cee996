// The structured-light accuracy experiments (docs/accuracy.md) run end to end through the CLI
// with --quick, and their figures are checked against simulator ground truth with generous
// bounds: a broken decoder, triangulation, fit or experiment makes these fail.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>

#include "apps/experiment_cli.hpp"

namespace fs = std::filesystem;
using inspect3d::test::ExperimentRun;
using inspect3d::test::number;
using inspect3d::test::slurp;
using nlohmann::json;

namespace {

// Runs `inspect3d experiment NAME --quick --json --seed 1`.
ExperimentRun run_experiment(const std::string& name) {
  return inspect3d::test::run_quick_experiment(name, "--seed 1");
}

}  // namespace

TEST(Experiments, ListNamesTheAccuracyExperiments) {
  const fs::path out =
      fs::temp_directory_path() / ("inspect3d_exp_list_" + std::to_string(::getpid()));
  ASSERT_EQ(std::system(
                (std::string("'") + INSPECT3D_CLI + "' experiment --list > '" + out.string() + "'")
                    .c_str()),
            0);
  const std::string list = slurp(out);
  fs::remove(out);
  for (const char* name : {"plane_steps", "noise_limit", "sphere", "bga", "coin"})
    EXPECT_NE(list.find(name), std::string::npos) << name;
  EXPECT_NE(list.find("\tcase end_cover_plain"), std::string::npos) << list;
}

// --case selects cases by name, and a name the experiment does not have is refused before any
// work (a misspelt case would otherwise run nothing and print an empty result).
TEST(Experiments, CaseMustBeOneOfTheExperimentsCases) {
  const ExperimentRun bad = inspect3d::test::run_quick_experiment("registration", "--case bunny");
  EXPECT_EQ(bad.exit_code, 2);
  EXPECT_NE(bad.err.find("'bunny' is not one of its cases"), std::string::npos) << bad.err;
  EXPECT_NE(bad.err.find("end_cover_plain"), std::string::npos) << bad.err;
  const ExperimentRun none = inspect3d::test::run_quick_experiment("sphere", "--case a");
  EXPECT_EQ(none.exit_code, 2);
  EXPECT_NE(none.err.find("it has none"), std::string::npos) << none.err;
}

TEST(Experiments, CaseRunsOnlyTheSelectedCase) {
  const ExperimentRun r =
      inspect3d::test::run_quick_experiment("registration", "--case end_cover_textured");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_TRUE(r.result.contains("end_cover_textured"));
  for (const char* other : {"bunny_textured", "bunny_plain", "end_cover_plain"})
    EXPECT_FALSE(r.result.contains(other)) << other;
  const json& part = r.result.at("end_cover_textured");
  EXPECT_EQ(part.at("trials"), 6);
  // The cover's exact symmetry, found on its mesh, gives the twins a trial is also scored against:
  // a pose right to the truth is right to its nearest twin too, never the other way round.
  EXPECT_NE(part.at("part_symmetry").get<std::string>().find("4-fold"), std::string::npos)
      << part.at("part_symmetry");
  EXPECT_GE(part.at("success_rate_up_to_symmetry").get<double>(),
            part.at("success_rate").get<double>());
  EXPECT_LE(part.at("false_trust_up_to_symmetry").get<int>(), part.at("false_trust").get<int>());
}

TEST(Experiments, PlaneStepsQuickMeasuresTheStepToAFewMicrometres) {
  const ExperimentRun r = run_experiment("plane_steps");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const json& j = r.result;
  EXPECT_EQ(j.at("experiment"), "plane_steps");
  // Truth: 0.1 mm along the projector axis, seen along a normal ~1 deg off it.
  EXPECT_NEAR(number(j, "/truth_step_along_normal_mm"), 0.1, 1e-3);
  for (const char* fam : {"gray_phase", "strip_edge", "line_shift", "multi_frequency"}) {
    SCOPED_TRACE(fam);
    const json& f = j.at("families").at(fam);
    EXPECT_EQ(f.at("status"), "");
    EXPECT_EQ(f.at("measured_steps"), 3);
    // Each fitted plane averages >10^4 points whose noise is ~10 um: the offset is good to well
    // under 1 um, so 5 um mean / 10 um max can only fail on a real bias (wrong triangulation
    // geometry, a step-dependent decoding error, a bad fit).
    EXPECT_LT(number(f, "/mean_abs_error_um"), 5.0);
    EXPECT_LT(number(f, "/max_abs_error_um"), 10.0);
    EXPECT_GT(number(f, "/mean_valid_points"), 10000.0);
  }
}

TEST(Experiments, NoiseLimitQuickMatchesThePhaseNoiseFormulaAndTheUncertainty) {
  const ExperimentRun r = run_experiment("noise_limit");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const json& c = r.result.at("configs");
  for (const char* name : {"gray_phase_N3", "gray_phase_N4", "gray_phase_N8"}) {
    SCOPED_TRACE(name);
    EXPECT_GT(number(c.at(name), "/pixels"), 3000.0);
    // ~7000 pixels x 3 degrees of freedom: the pooled sigma is known to ~1 %, so the goal of
    // <= 1.1 (and no more than 10 % below the limit either) is a fair test of the whole chain.
    const double ratio = number(c.at(name), "/ratio_measured_over_predicted");
    EXPECT_LE(ratio, 1.1);
    EXPECT_GE(ratio, 0.9);
    const double unc = number(c.at(name), "/ratio_measured_over_uncertainty");
    EXPECT_GT(unc, 0.8);  // the 20 % goal of docs/accuracy.md
    EXPECT_LT(unc, 1.2);
  }
  // Edge families: the per-point uncertainty from the sensor model and from the image-estimated
  // noise must both predict the scatter within 20 % (quick run: strip_edge 0.89 / 0.89,
  // line_shift 1.00 / 0.86).
  for (const char* name : {"strip_edge", "line_shift"}) {
    const json& f = c.at(name);
    EXPECT_GT(number(f, "/pixels"), 3000.0) << name;
    for (const char* ptr :
         {"/ratio_measured_over_uncertainty", "/estimated_noise/ratio_measured_over_uncertainty"}) {
      SCOPED_TRACE(std::string(name) + ptr);
      EXPECT_GT(number(f, ptr), 0.8);
      EXPECT_LT(number(f, ptr), 1.2);
    }
  }
}

TEST(Experiments, SphereQuickFitsTheRadius) {
  const ExperimentRun r = run_experiment("sphere");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  for (const char* fam : {"gray_phase", "strip_edge"}) {
    SCOPED_TRACE(fam);
    const json& f = r.result.at("families").at(fam);
    EXPECT_GT(number(f, "/valid_points"), 5000.0);
    // Binned camera at 900 mm: ~0.1 mm point noise over a ~100 mm cap of >5000 points; a
    // radius off by 0.2 mm means a scale or geometry error, not noise.
    EXPECT_LT(std::abs(number(f, "/radius_error_um")), 200.0);
    EXPECT_LT(number(f, "/fit_residual_rms_um"), 300.0);
  }
}

TEST(Experiments, BgaQuickMeasuresEveryBumpHeight) {
  const ExperimentRun r = run_experiment("bga");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const json& f = r.result.at("families").at("strip_edge");
  EXPECT_EQ(f.at("bumps_measured"), 9);
  // Heights within 0.38-0.42 mm; the strip-edge points on a bump have ~5 um noise, so a mean
  // error over 20 um or a scatter over 25 um is a systematic failure (wrong plane, wrong top).
  EXPECT_NEAR(number(f, "/mean_height_mm"), number(f, "/truth_mean_height_mm"), 0.02);
  EXPECT_LT(number(f, "/error/std_um"), 25.0);
  EXPECT_LT(number(f, "/error/max_abs_um"), 50.0);
}

TEST(Experiments, CoinQuickStripEdgeMeasuresInAndOutsideSaturation) {
  const ExperimentRun r = run_experiment("coin");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const json& j = r.result;
  // The polished face must both saturate (the mirror direction) and not be all saturated.
  EXPECT_GT(number(j, "/saturated_fraction"), 0.02);
  EXPECT_LT(number(j, "/saturated_fraction"), 0.9);
  const json& se = j.at("families").at("strip_edge");
  EXPECT_GT(number(se, "/unsaturated_area/valid_fraction"), 0.5);
  EXPECT_LT(number(se, "/unsaturated_area/median_abs_error_um"), 30.0);
  // The paper's claim (Sec. IV-B): strip edges keep measuring where phase shifting, which
  // rejects saturated samples, cannot.
  const json& ps = j.at("families").at("gray_phase");
  EXPECT_GT(number(se, "/saturated_area/valid_fraction"),
            number(ps, "/saturated_area/valid_fraction"));
  EXPECT_GT(number(se, "/saturated_area/valid_fraction"), 0.9);
  EXPECT_LT(number(se, "/saturated_area/median_abs_error_um"), 30.0);
}
