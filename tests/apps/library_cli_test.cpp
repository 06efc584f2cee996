// inspect3d library build / info as a user runs them (a CAD mesh of the procedural end cover).
#include <gtest/gtest.h>
#include <unistd.h>

#include <nlohmann/json.hpp>

#include "apps/cli_run.hpp"
#include "inspect3d/core/ply.hpp"
#include "inspect3d/sim/scenes.hpp"

namespace inspect3d::test {
namespace {

namespace fs = std::filesystem;

class LibraryCli : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("inspect3d_library_cli_" + std::to_string(::getpid()));
    fs::remove_all(dir_);
    fs::create_directories(dir_);
    sim::EndCoverParams p;
    p.segments = 128;
    write_ply(dir_ / "cover.ply", sim::make_end_cover_scene(p).merged_mesh());
  }
  void TearDown() override { fs::remove_all(dir_); }
  fs::path dir_;
};

TEST_F(LibraryCli, BuildsFromACadMeshAndReportsIt) {
  const CliRun b = run_cli(
      "library build --mesh cover.ply --keyframes 6 --texture speckle --binning 4 -o lib", dir_);
  ASSERT_EQ(b.exit_code, 0) << b.out << b.err;
  const auto j = nlohmann::json::parse(slurp(dir_ / "lib/library.json"));
  ASSERT_TRUE(j.contains("keyframes"));
  EXPECT_EQ(j["keyframes"].size(), 6u);
  // The model is stored once, whatever the keyframe count.
  int clouds = 0;
  for (const auto& e : fs::directory_iterator(dir_ / "lib"))
    clouds += e.path().filename() == "model.ply";
  EXPECT_EQ(clouds, 1);
  const CliRun i = run_cli("library info lib", dir_);
  EXPECT_EQ(i.exit_code, 0) << i.out << i.err;
  EXPECT_NE(i.out.find("keyframe"), std::string::npos) << i.out;
}

TEST_F(LibraryCli, BadInputExitsTwoAndWritesNothing) {
  std::ofstream(dir_ / "broken.ply") << "ply\nformat ascii 1.0\nelement vertex 3\n";
  for (const std::string args : {"--mesh missing.stl", "--mesh broken.ply", "--views cover.ply"}) {
    const CliRun r = run_cli("library build " + args + " -o lib", dir_);
    EXPECT_EQ(r.exit_code, 2) << args << ": " << r.out << r.err;
    EXPECT_FALSE(fs::exists(dir_ / "lib")) << args;
  }
  const CliRun info = run_cli("library info nowhere", dir_);
  EXPECT_EQ(info.exit_code, 2) << info.out << info.err;
}

}  // namespace
}  // namespace inspect3d::test
