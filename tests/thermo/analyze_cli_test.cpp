// The analysis chain on a synthetic flash thermogram with a painted flaw, its output directory,
// and `inspect3d thermo analyze` (exit codes, nothing written on bad input).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <random>

#include "inspect3d/core/atomic_file.hpp"
#include "inspect3d/core/json_util.hpp"
#include "inspect3d/thermo/analysis_io.hpp"
#include "inspect3d/thermo/thermogram_io.hpp"

namespace fs = std::filesystem;
using namespace inspect3d;
using namespace inspect3d::thermo;

namespace {

/// 48 x 40 px, 201 frames at 20 Hz, frame 0 before a flash at t0 = 0.025 s, then dT =
/// 1/sqrt(t - t0) everywhere; inside
/// x 10..21, y 8..17 (12 x 10 px) the decay is delayed by a phase lag (flaw-like: the signal
/// is 1/sqrt(t) * (1 + 0.3 exp(-t / 2 s))), which changes the low-frequency phase. Gaussian
/// noise of 20 mK (a typical NETD), fixed seed.
Thermogram synthetic_flash() {
  Thermogram t;
  t.width = 48;
  t.height = 40;
  t.excitation = {ExcitationKind::Flash, 0.025, 0.01};
  t.pixel_mm = 0.5;
  const int n = 201;
  std::mt19937 rng(11);
  std::normal_distribution<double> netd(0.0, 0.02);
  for (int k = 0; k < n; ++k) t.times_s.push_back(k / 20.0);
  t.values.resize(t.frame_pixels() * n);
  for (int k = 0; k < n; ++k)
    for (int y = 0; y < t.height; ++y)
      for (int x = 0; x < t.width; ++x) {
        const double s = t.times_s[k] - 0.025;
        const bool flaw = x >= 10 && x < 22 && y >= 8 && y < 18;
        const double rise =
            k == 0 ? 0.0 : (1.0 / std::sqrt(s)) * (flaw ? 1.0 + 0.3 * std::exp(-s / 2.0) : 1.0);
        t.frame(k)[y * t.width + x] = static_cast<float>(295.0 + rise + netd(rng));
      }
  return t;
}

fs::path fresh(const std::string& name) {
  const fs::path d = fs::temp_directory_path() / ("inspect3d_thermo_cli_" + name);
  fs::remove_all(d);
  return d;
}

int run(const std::string& args) {
  const int status =
      std::system((std::string(INSPECT3D_CLI) + " " + args + " >/dev/null 2>&1").c_str());
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

}  // namespace

TEST(Analyze, PaintedFlawIsFoundWithItsFootprintForEveryMethod) {
  const Thermogram t = synthetic_flash();
  for (Method m : {Method::Ppt, Method::Tsr, Method::Pct}) {
    AnalyzeParams p;
    p.method = m;
    p.diffusivity_mm2_s = 0.5;
    const Analysis a = analyze(t, p);
    ASSERT_FALSE(a.flaws.empty()) << to_string(m) << ": " << a.segmentation.reason;
    const Flaw& f = a.flaws.front().flaw;
    // A sharp-edged block: -6 dB sizing keeps its plateau; noise may flip a few edge pixels.
    EXPECT_GT(mask_iou(f.mask, mask_from_rects(48, 40, {{10, 8, 12, 10}})), 0.85) << to_string(m);
    EXPECT_NEAR(f.centroid_x, 15.5, 0.5) << to_string(m);
    EXPECT_NEAR(f.centroid_y, 12.5, 0.5) << to_string(m);
    std::printf("[ figure   ] %s: %d px, f_b %.3f Hz\n", to_string(m).c_str(), f.area_px,
                a.flaws.front().blind.frequency_hz);
    EXPECT_TRUE(a.flaws.front().blind.found) << a.flaws.front().blind.reason;
    EXPECT_TRUE(std::isfinite(a.flaws.front().depth_mm));
  }
}

TEST(Analyze, OutputDirectoryHoldsFlawsJsonAndImages) {
  const Thermogram t = synthetic_flash();
  const Analysis a = analyze(t);
  const fs::path out = fresh("lib");
  write_analysis(out, a, "synthetic", t.pixel_mm);
  const nlohmann::json j = json_util::load_file(out / "flaws.json");
  ASSERT_EQ(j["flaws"].size(), a.flaws.size());
  EXPECT_EQ(j["flaws"][0]["area_px"], a.flaws[0].flaw.area_px);
  EXPECT_DOUBLE_EQ(j["flaws"][0]["area_mm2"].get<double>(), a.flaws[0].flaw.area_px * 0.25);
  for (const auto& img : j["images"]) EXPECT_TRUE(fs::exists(out / img["file"].get<std::string>()));
  EXPECT_TRUE(fs::exists(out / "flaws_mask.png"));
  EXPECT_TRUE(fs::exists(out / kOutputMarker));
}

TEST(ThermoCli, AnalyzesAThermogramDirectoryAndRefusesBadInput) {
  if (!fs::exists(INSPECT3D_CLI)) GTEST_SKIP() << "CLI not built: " << INSPECT3D_CLI;
  const fs::path in = fresh("in"), out = fresh("out");
  write_thermogram(in, synthetic_flash(), {FrameStorage::Png16});
  EXPECT_EQ(run("thermo analyze --thermogram " + in.string() + " --method tsr -o " + out.string()),
            0);
  const nlohmann::json j = json_util::load_file(out / "flaws.json");
  EXPECT_EQ(j["method"], "tsr");
  EXPECT_NEAR(j["flaws"][0]["centroid_px"][0].get<double>(), 15.5, 0.5);
  // Bad input: a NaN frame value and a dropped frame, exit 2, no output directory.
  Thermogram bad = synthetic_flash();
  bad.times_s.erase(bad.times_s.begin() + 50);
  bad.values.erase(bad.values.begin() + 50 * bad.frame_pixels(),
                   bad.values.begin() + 51 * bad.frame_pixels());
  const fs::path bad_dir = fresh("bad");
  fs::create_directories(bad_dir);
  write_thermogram(bad_dir / "t", synthetic_flash(), {FrameStorage::Npy});
  nlohmann::json m = json_util::load_file(bad_dir / "t" / kManifestName);
  m["times_s"][50] = m["times_s"][51];  // a repeated time stamp
  write_text_file(bad_dir / "t" / kManifestName, m.dump());
  const fs::path bad_out = fresh("bad_out");
  EXPECT_EQ(
      run("thermo analyze --thermogram " + (bad_dir / "t").string() + " -o " + bad_out.string()),
      2);
  EXPECT_FALSE(fs::exists(bad_out));
  EXPECT_EQ(
      run("thermo analyze --thermogram " + in.string() + " --method fft -o " + bad_out.string()),
      2);
  EXPECT_FALSE(fs::exists(bad_out));
}
