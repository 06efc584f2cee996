// `inspect3d thermo simulate`: a thermogram directory the readers accept, with simulation.json
// (truth) beside the manifest; bad input exits 2 and writes nothing.
#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>

#include "inspect3d/core/atomic_file.hpp"
#include "inspect3d/thermo/sim_thermogram.hpp"
#include "inspect3d/thermo/thermogram_io.hpp"

namespace fs = std::filesystem;
using namespace inspect3d;

namespace {

int cli(const std::string& args) {
  const int status =
      std::system((std::string(INSPECT3D_CLI) + " " + args + " >/dev/null 2>&1").c_str());
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

}  // namespace

TEST(SimCli, WritesAThermogramWithItsTruthAndRefusesBadInput) {
  if (!fs::exists(INSPECT3D_CLI)) GTEST_SKIP() << "CLI not built: " << INSPECT3D_CLI;
  const fs::path out = fs::temp_directory_path() / "inspect3d_thermo_sim_cli";
  fs::remove_all(out);
  const std::string common =
      " thermo simulate --material cfrp --width-mm 30 --height-mm 20 --thickness-mm 2 --dx 1 "
      "--frames 20 --fps 10 --camera-width 40 --camera-height 30 --fiducial 8,10 ";
  EXPECT_EQ(cli(common + "--flaw hole:20,10,6,0.5 --flaw delam:24,10,4,1,0.05 -o " + out.string()),
            0);
  const thermo::Thermogram t = thermo::read_thermogram_dir(out);
  EXPECT_EQ(t.width, 40);
  EXPECT_EQ(t.frames(), 20);
  EXPECT_EQ(t.excitation.kind, thermo::ExcitationKind::Flash);
  const nlohmann::json truth = nlohmann::json::parse(read_text_file(out / "simulation.json"));
  ASSERT_EQ(truth["holes"].size(), 1u);
  // The default camera looks straight down at the plate centre (15, 10) mm = image centre.
  const double pixel_mm = 18.0 / 30;  // 20 mm less 1 mm each side over 30 px (height limits)
  EXPECT_NEAR(truth["holes"][0]["centre_px"][0].get<double>(), 19.5 + 5.0 / pixel_mm, 1e-6);
  EXPECT_NEAR(truth["holes"][0]["centre_px"][1].get<double>(), 14.5, 1e-6);
  EXPECT_NEAR(t.pixel_mm, pixel_mm, 1e-9);
  EXPECT_EQ(truth["delaminations"].size(), 1u);
  EXPECT_EQ(truth["fiducials"].size(), 1u);
  EXPECT_FALSE(fs::exists(out / "thermogram"));  // the staging subfolder was moved up

  const fs::path bad = fs::temp_directory_path() / "inspect3d_thermo_sim_cli_bad";
  fs::remove_all(bad);
  EXPECT_EQ(cli(common + "--flaw hole:20,10,6,2.5 -o " + bad.string()), 2);  // depth >= L
  EXPECT_EQ(cli(common + "--flaw hole:20,10,x,0.5 -o " + bad.string()), 2);
  EXPECT_EQ(cli(common + "--flaw crack:20,10,6,0.5 -o " + bad.string()), 2);
  EXPECT_EQ(cli(common + "--flaw hole:50,10,6,0.5 -o " + bad.string()), 2);  // off the plate
  EXPECT_FALSE(fs::exists(bad));
  fs::remove_all(out);
}
