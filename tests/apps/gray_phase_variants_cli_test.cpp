// gray_phase variants through `inspect3d simulate` + `reconstruct`: the complementary Gray code
// with an edge offset and the sequence without complements or references render, load and
// reconstruct the simulated plane (z = 0, manifest truth) as the plain sequence does.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>

#include "apps/cli_run.hpp"
#include "apps/small_rig.hpp"
#include "inspect3d/core/capture.hpp"
#include "inspect3d/core/ply.hpp"

namespace fs = std::filesystem;
using inspect3d::test::CliRun;
using inspect3d::test::run_cli;

namespace {

struct TempDir {
  fs::path path =
      fs::temp_directory_path() / ("inspect3d_gray_variants_cli_" + std::to_string(::getpid()));
  TempDir() { fs::create_directories(path); }
  ~TempDir() { fs::remove_all(path); }
};

struct Result {
  size_t points = 0;
  double max_abs_z = 0;  ///< mm, distance to the true plane z = 0
};

Result simulate_and_reconstruct(const fs::path& dir, const std::string& name,
                                const std::string& extra_fields) {
  std::ofstream(dir / (name + ".json"))
      << R"({"sequence": {"family": "gray_phase", "axes": ["x"], "steps": 12, "periods_px": [16])"
      << extra_fields << "}}";
  const CliRun sim = run_cli("simulate --scene plane --rig small_rig.json --sequence " + name +
                                 ".json --rays-per-pixel 1 --seed 3 -o " + name,
                             dir);
  EXPECT_EQ(sim.exit_code, 0) << sim.err;
  const CliRun rec = run_cli("reconstruct " + name + " -o " + name + ".ply", dir);
  EXPECT_EQ(rec.exit_code, 0) << rec.err;
  const inspect3d::PointCloud c = inspect3d::read_ply(dir / (name + ".ply")).cloud;
  Result r;
  for (size_t i = 0; i < c.size(); ++i) {
    if (!c.is_valid(i)) continue;
    ++r.points;
    r.max_abs_z = std::max(r.max_abs_z, std::abs(double(c.positions[i].z() + c.origin.z())));
  }
  return r;
}

}  // namespace

TEST(GrayPhaseVariantsCli, ComplementaryAndNoReferenceSequencesReconstructThePlane) {
  TempDir tmp;
  inspect3d::test::write_small_rig(tmp.path);
  const Result plain = simulate_and_reconstruct(tmp.path, "plain", "");
  const Result cgc = simulate_and_reconstruct(
      tmp.path, "cgc", R"(, "complementary_gray": true, "gray_offset_px": 0.5)");
  const Result noref =
      simulate_and_reconstruct(tmp.path, "noref", R"(, "complements": false, "references": false)");
  // The manifest keeps the new fields (read back by the loader's rules).
  const inspect3d::Capture cap = inspect3d::load_capture(tmp.path / "cgc");
  EXPECT_TRUE(cap.manifest.sequence.complementary_gray);
  EXPECT_EQ(cap.manifest.sequence.gray_offset_px, 0.5);
  ASSERT_GT(plain.points, 1000u);
  // A wrong fringe order moves a point by a period (16 projector px, several mm here); the
  // plane's noise is tens of µm, so 0.5 mm separates the two. Point counts agree within 2 %
  // (the variants differ only in how the order is found, not in which pixels are lit).
  for (const Result& r : {plain, cgc, noref}) {
    EXPECT_LT(r.max_abs_z, 0.5);
    EXPECT_NEAR(double(r.points), double(plain.points), 0.02 * plain.points);
  }
}
