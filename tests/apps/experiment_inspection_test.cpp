// inspect3d experiment inspection's cases (docs/accuracy.md, "Inspection (issue 9)"): textured
// parts against a library, plain ones against the CAD mesh by geometry alone. The plain quick case
// runs end to end through the CLI; its figures are checked against the simulator's truth where
// they do not depend on open alignment questions (a chip > 1 mm deep must be found).
#include <gtest/gtest.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>

#include "apps/experiment_cli.hpp"

namespace fs = std::filesystem;
using inspect3d::test::ExperimentRun;
using inspect3d::test::slurp;
using nlohmann::json;

TEST(ExperimentInspection, ListsItsTexturedAndPlainCases) {
  const fs::path out =
      fs::temp_directory_path() / ("inspect3d_exp_insp_list_" + std::to_string(::getpid()));
  ASSERT_EQ(std::system(
                (std::string("'") + INSPECT3D_CLI + "' experiment --list > '" + out.string() + "'")
                    .c_str()),
            0);
  const std::string list = slurp(out);
  fs::remove(out);
  size_t at = list.find("\ninspection\t");
  ASSERT_NE(at, std::string::npos) << list;
  // The cases are the tab-indented lines after the experiment's own, up to the next experiment.
  std::string cases;
  for (at = list.find('\n', at + 1); at != std::string::npos && list.compare(at + 1, 1, "\t") == 0;
       at = list.find('\n', at + 1))
    cases += list.substr(at + 1, list.find('\n', at + 1) - at);
  for (const char* c : {"end_cover_textured", "bunny_textured", "end_cover_plain", "bunny_plain"})
    EXPECT_NE(cases.find(std::string("\tcase ") + c + "\n"), std::string::npos) << c << "\n"
                                                                                << cases;
}

TEST(ExperimentInspection, CaseMustBeOneOfItsCases) {
  const ExperimentRun bad = inspect3d::test::run_quick_experiment("inspection", "--case end_cover");
  EXPECT_EQ(bad.exit_code, 2);
  EXPECT_NE(bad.err.find("'end_cover' is not one of its cases"), std::string::npos) << bad.err;
}

// The plain end cover (no print, 4-fold symmetric): inspected against the CAD mesh, its symmetry
// found, and the defective part fails because its chip (the seed's deepest defect, > 1 mm) is
// found, possibly at a symmetric copy of its spot. Only this case runs and is reported.
TEST(ExperimentInspection, QuickPlainEndCoverUsesTheMeshAndFindsTheChip) {
  const ExperimentRun r =
      inspect3d::test::run_quick_experiment("inspection", "--seed 1 --case end_cover_plain");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const json& j = r.result;
  EXPECT_TRUE(j.at("libraries").empty()) << j.at("libraries").dump();
  EXPECT_EQ(j.at("plain_references").at("end_cover_plain").at("kind"), "mesh");
  EXPECT_FALSE(j.at("parts").contains("end_cover"));
  EXPECT_TRUE(j.at("parts").contains("end_cover_plain"));
  EXPECT_FALSE(j.contains("overall"));  // the textured parts' total: none ran
  ASSERT_TRUE(j.contains("overall_plain"));
  ASSERT_EQ(j.at("runs").size(), 1u);
  const json& run = j.at("runs").at(0);
  EXPECT_EQ(run.at("case"), "end_cover_plain");
  EXPECT_NE(run.at("reference_symmetry").get<std::string>().find("4-fold"), std::string::npos)
      << run.at("reference_symmetry");
  EXPECT_EQ(run.at("defective").at("views"), 6);
  EXPECT_EQ(run.at("defective").at("verdict"), "does_not_conform");
  int chips = 0;
  for (const json& d : run.at("defects")) {
    if (d.at("type") != "missing_material") continue;
    ++chips;
    EXPECT_TRUE(d.at("detected").get<bool>()) << d.dump();
    EXPECT_LT(d.at("truth_peak_um").get<double>(), -1000.0) << d.dump();  // > 1 mm deep
  }
  EXPECT_EQ(chips, 1);
  // View 4 of the clean part was once trusted 179.95 deg wrong, flipped upside down (fitness
  // 0.61), which turns about the near-revolution axis alone never undo: 3 false defects and
  // "does not conform" (PairwiseParams::near_axis_flips). "Ok but wrong": a trusted view whose
  // true error exceeds 0.1 deg or 30 um.
  const json& clean = run.at("clean");
  EXPECT_EQ(clean.at("verdict"), "conforms") << clean.dump();
  EXPECT_EQ(clean.at("false_defects"), 0) << clean.dump();
  EXPECT_EQ(clean.at("views_ok_but_wrong"), 0) << clean.at("wrong_views").dump();
}
