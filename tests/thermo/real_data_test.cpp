// The two public thermograms of ../shared/data/thermography (README §6): the PMMA step-heating
// cube (three flat-bottom holes, 1, 2, 3 mm deep, one per 32 x 32 tile, left to right) and the
// pyThermoNDT simulation (one inclusion at 1.334 mm, ground-truth mask). Printed figures are
// what the report quotes.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <filesystem>

#include "inspect3d/thermo/analyze.hpp"
#include "inspect3d/thermo/thermogram_io.hpp"

namespace fs = std::filesystem;
using namespace inspect3d;
using namespace inspect3d::thermo;

namespace {

fs::path shared(const std::string& rel) { return fs::path(INSPECT3D_SHARED_DATA) / rel; }
const char kPmma[] = "thermography/pmma_step_heating/sample32x32.mat";
const char kPyThermoNdt[] = "thermography/pythermondt_sim/example-data2.hdf5";

/// PMMA diffusivity, mm^2/s: k 0.19 W/(m K), rho 1190 kg/m^3, cp 1470 J/(kg K) (typical
/// handbook values; the source does not give the plate's).
constexpr double kPmmaDiffusivity = 0.11;

/// The tile's sound reference of README §6a: its top and bottom 3 rows.
ImageU8 tile_sound() { return mask_from_rects(32, 32, {{0, 0, 32, 3}, {0, 29, 32, 3}}); }

/// README §6a reference contrast: centre 8 x 8 mean minus the mean of the top and bottom 3 rows
/// of the tile, baseline-subtracted. The README does not say which baseline; the mean over the
/// first second (frames 0..4) reproduces its table to 0.005 K, frame 0 alone only to 0.035 K.
double reference_contrast(const Thermogram& t, int tile, int frame) {
  auto contrast = [&](int k) {
    double centre = 0, rows = 0;
    for (int y = 0; y < 32; ++y)
      for (int x = 0; x < 32; ++x) {
        const double v = t.at(tile * 32 + x, y, k);
        if (x >= 12 && x < 20 && y >= 12 && y < 20) centre += v;
        if (y < 3 || y >= 29) rows += v;
      }
    return centre / 64 - rows / 192;
  };
  double baseline = 0.0;
  for (int k = 0; k < 5; ++k) baseline += contrast(k) / 5;
  return contrast(frame) - baseline;
}

Analysis analyze_tile(const Thermogram& all, int tile, Method method) {
  AnalyzeParams p;
  p.method = method;
  p.diffusivity_mm2_s = kPmmaDiffusivity;
  p.background.kind = BackgroundKind::SoundMean;
  p.background.sound = tile_sound();
  return analyze(crop(all, tile * 32, 0, 32, 32), p);
}

}  // namespace

TEST(RealPmma, ReferenceContrastsMatchTheReadme) {
  if (!fs::exists(shared(kPmma))) GTEST_SKIP() << "no shared data";
  const Thermogram t = read_thermogram(shared(kPmma));
  // README table (K) at 10 s (frame 50), 25 s (125), 49.8 s (249), two decimals: tolerance 0.006.
  const double table[3][3] = {{5.37, 16.15, 26.72}, {0.35, 3.31, 9.34}, {-0.08, 0.18, 2.44}};
  const int frames[3] = {50, 125, 249};
  for (int tile = 0; tile < 3; ++tile)
    for (int i = 0; i < 3; ++i)
      EXPECT_NEAR(reference_contrast(t, tile, frames[i]), table[tile][i], 0.006)
          << "tile " << tile << " frame " << frames[i];
}

TEST(RealPmma, ThreeHolesFoundCentredAndRankedByDepth) {
  if (!fs::exists(shared(kPmma))) GTEST_SKIP() << "no shared data";
  const Thermogram all = read_thermogram(shared(kPmma));
  for (Method method : {Method::Ppt, Method::Tsr}) {
    double depth[3] = {0, 0, 0};
    for (int tile = 0; tile < 3; ++tile) {
      const Analysis a = analyze_tile(all, tile, method);
      ASSERT_FALSE(a.flaws.empty())
          << to_string(method) << " tile " << tile << ": " << a.segmentation.reason;
      const FlawReport& f = a.flaws.front();
      std::printf(
          "[ figure   ] %s tile %d (%d mm): map '%s', flaw x %d..%d y %d..%d, %d px, "
          "centroid (%.1f, %.1f), f_b %.4f Hz, depth %.2f mm\n",
          to_string(method).c_str(), tile, tile + 1, a.map_what.c_str(), f.flaw.x_min, f.flaw.x_max,
          f.flaw.y_min, f.flaw.y_max, f.flaw.area_px, f.flaw.centroid_x, f.flaw.centroid_y,
          f.blind.frequency_hz, f.depth_mm);
      // The hole is 15 mm, ~20 px at the README's ~0.75 mm/px, in the middle of its crop: the
      // centroid within 5 px of the tile centre, the -6 dB footprint 12..26 px across.
      EXPECT_LT(std::hypot(f.flaw.centroid_x - 15.5, f.flaw.centroid_y - 15.5), 5.0);
      EXPECT_GE(f.flaw.x_max - f.flaw.x_min + 1, 12);
      EXPECT_LE(f.flaw.x_max - f.flaw.x_min + 1, 26);
      EXPECT_GE(f.flaw.y_max - f.flaw.y_min + 1, 12);
      EXPECT_LE(f.flaw.y_max - f.flaw.y_min + 1, 26);
      ASSERT_TRUE(f.blind.found) << f.blind.reason;
      depth[tile] = f.depth_mm;
    }
    EXPECT_LT(depth[0], depth[1]) << to_string(method);  // 1 mm < 2 mm
    EXPECT_LT(depth[1], depth[2]) << to_string(method);  // 2 mm < 3 mm
  }
}

TEST(RealPyThermoNdt, InclusionFoundWithIouAndDepth) {
  if (!fs::exists(shared(kPyThermoNdt))) GTEST_SKIP() << "no shared data";
  const PyThermoNdtFile file = read_pythermondt(shared(kPyThermoNdt));
  for (Method method : {Method::Ppt, Method::Tsr, Method::Pct}) {
    AnalyzeParams p;
    p.method = method;
    // README §6b: the first ~20 frames carry the simulation mesh, the plate edges a gradient.
    p.ppt.first_frame = p.tsr.first_frame = p.pct.first_frame = 20;
    p.background.margin_px = 8;
    p.diffusivity_mm2_s = 0.4469;  // alpha3 of SimulationParameter, m^2/s * 1e6
    const Analysis a = analyze(file.thermogram, p);
    ASSERT_FALSE(a.flaws.empty()) << a.segmentation.reason;
    const FlawReport& f = a.flaws.front();
    const double iou = mask_iou(f.flaw.mask, file.defect_mask);
    std::printf(
        "[ figure   ] %s: map '%s', flaw %d px, centroid (%.1f, %.1f), IoU %.3f, "
        "f_b %.4f Hz, depth %.3f mm (stated 1.334)\n",
        to_string(method).c_str(), a.map_what.c_str(), f.flaw.area_px, f.flaw.centroid_x,
        f.flaw.centroid_y, iou, f.blind.frequency_hz, f.depth_mm);
    // Truth: centroid col 57.2, row 73.0. In-plane conduction (k1 = 16 k3) blurs the footprint,
    // so IoU of a thresholded map stays well below 1: measured 0.56 (PCT) to 0.68 (PPT).
    EXPECT_LT(std::hypot(f.flaw.centroid_x - 57.2, f.flaw.centroid_y - 73.0), 3.0);
    EXPECT_GT(iou, method == Method::Pct ? 0.45 : 0.55);
    ASSERT_TRUE(f.blind.found) << f.blind.reason;
    // Not a calibrated estimate (C1 from the literature, threshold-defined f_b): measured
    // 0.71 mm, 0.54 x the stated depth. The bound only guards against gross regressions.
    EXPECT_GT(f.depth_mm, 0.4 * 1.334);
    EXPECT_LT(f.depth_mm, 1.6 * 1.334);
  }
}
