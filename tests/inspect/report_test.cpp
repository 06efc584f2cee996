// The report's values against the hand-built inspection they describe (report_fixture.hpp): the
// JSON equals the inputs, statistics equal a brute-force computation, NaN becomes null, the PLY
// colours follow the colour map, and the pictures show the known deviations where they are.
#include "inspect3d/inspect/report.hpp"

#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <filesystem>

#include "inspect/report_fixture.hpp"
#include "inspect3d/core/atomic_file.hpp"
#include "inspect3d/core/error.hpp"
#include "inspect3d/core/ply.hpp"

namespace inspect3d::inspect {
namespace {
using namespace report_fixture;

TEST(ReportColourMap, KnownDeviations) {
  const ColourMap map{0.1};
  const ToleranceBand band = ToleranceBand::symmetric(0.05);
  EXPECT_EQ(map(0.0, band), ColourMap::kInside);
  EXPECT_EQ(map(0.05, band), ColourMap::kInside);  // the limits belong to the band
  EXPECT_EQ(map(-0.05, band), ColourMap::kInside);
  // t = (0.06 - 0.05) / (0.1 - 0.05) = 0.2 of the way from yellow (255,215,0) to red (200,0,0).
  EXPECT_EQ(map(0.06, band), (Rgb{244, 172, 0}));
  // t = 0.8 from cyan (0,200,230) to blue (20,30,190): (16, 64, 198).
  EXPECT_EQ(map(-0.09, band), (Rgb{16, 64, 198}));
  EXPECT_EQ(map(0.5, band), ColourMap::kAboveEnd);  // clamped
  EXPECT_EQ(map(-0.5, band), ColourMap::kBelowEnd);
  EXPECT_EQ(map(kNaN, band), ColourMap::kNoDeviation);
}

TEST(ReportColourMap, RangeDefaultsToTwiceTheWidestLimitAndMustExceedIt) {
  const Synthetic s = make_synthetic(2.0, true);
  EXPECT_DOUBLE_EQ(make_colour_map(s.params, {}).range_mm, 0.16);  // region band 0.08
  ReportParams narrow;
  narrow.colour_range_mm = 0.08;
  EXPECT_THROW((void)make_colour_map(s.params, narrow), InputError);
  narrow.colour_range_mm = kNaN;
  EXPECT_THROW((void)make_colour_map(s.params, narrow), InputError);
}

// Brute force: deviations of valid points with a finite value, band by the fixture's rule.
struct Brute {
  std::vector<double> d;
  size_t within = 0;
};
Brute brute_force(const PointCloud& c) {
  Brute b;
  const auto& dev = c.scalar("deviation")->values;
  for (size_t i = 0; i < c.size(); ++i) {
    if (!std::isfinite(dev[i])) continue;
    b.d.push_back(dev[i]);
    const double tol = c.positions[i].y() <= -14.5 ? 0.08 : 0.05;
    b.within += std::abs(dev[i]) <= tol ? 1 : 0;
  }
  std::sort(b.d.begin(), b.d.end());
  return b;
}

TEST(ReportJson, SummaryMatchesInputs) {
  const Synthetic s = make_synthetic(1.0, true);
  ReportParams rp;
  rp.command_line_info = {{"argv", {"inspect3d", "inspect"}}, {"bad", kNaN}};
  const nlohmann::json j = summary_json(s.result, s.reference, s.params, rp);
  EXPECT_EQ(j["schema_version"], 1);
  EXPECT_EQ(j["verdict"], "does_not_conform");
  EXPECT_EQ(j["reason"], s.result.verdict.reason);
  EXPECT_EQ(j["alignment_status"], reg::to_string(reg::RegistrationStatus::LowOverlap));
  EXPECT_EQ(j["tolerance"]["default_mm"]["upper"], 0.05);
  EXPECT_EQ(j["tolerance"]["regions"][0]["name"], "front");
  EXPECT_EQ(j["reference"]["kind"], "mesh");
  EXPECT_EQ(j["reference"]["triangles"], s.reference.mesh->triangles.size());
  EXPECT_EQ(j["reference"]["chordal_tolerance_mm"], 0.01);
  ASSERT_EQ(j["views"].size(), 2u);
  const auto& v0 = j["views"][0];
  const auto& v1 = j["views"][1];
  EXPECT_EQ(v0["alignment"]["status"], "ok");
  EXPECT_EQ(v0["alignment"]["fitness"], 0.93);
  EXPECT_EQ(v0["alignment"]["inlier_rmse_mm"], 0.021);
  EXPECT_EQ(v0["true_rotation_error_deg"], 0.01);
  EXPECT_EQ(v0["points"], 5000);
  EXPECT_EQ(v0["timings_ms"]["fine"], 20.0);
  EXPECT_EQ(v1["name"], s.result.views[1].name);
  EXPECT_EQ(v1["alignment"]["reason"], "fitness 0.12 below 0.3");
  EXPECT_TRUE(v1["alignment"]["inlier_rmse_mm"].is_null());  // NaN -> null
  EXPECT_FALSE(v1.contains("true_rotation_error_deg"));      // no truth -> absent
  EXPECT_EQ(v1["defects"], 2);
  EXPECT_EQ(j["counts"]["views_aligned_ok"], 1);
  EXPECT_EQ(j["counts"]["views_used"], 1);
  EXPECT_EQ(j["counts"]["view_artefacts"], 1);
  EXPECT_EQ(j["coverage"], 0.87);
  EXPECT_EQ(j["counts"]["defects_by_verdict"]["undecided"], 1);
  EXPECT_EQ(j["timings"]["wall_ms"], 1234.5);
  EXPECT_EQ(j["colour_map"]["range_mm"], 0.16);
  EXPECT_TRUE(j["command_line"]["bad"].is_null());
  EXPECT_EQ(j["command_line"]["argv"][1], "inspect");

  const Brute b = brute_force(s.result.combined);
  const auto& st = j["deviation_mm"];
  ASSERT_EQ(st["count"], b.d.size());
  EXPECT_EQ(j["counts"]["combined_points"], s.result.combined.size());
  double sum = 0, sq = 0;
  for (double d : b.d) sum += d, sq += d * d;
  const double n = double(b.d.size()), mean = sum / n;
  // Doubles summed in different orders: 1e-12 mm is far below any printed digit.
  EXPECT_NEAR(st["mean"].get<double>(), mean, 1e-12);
  EXPECT_NEAR(st["rms"].get<double>(), std::sqrt(sq / n), 1e-12);
  EXPECT_NEAR(st["std"].get<double>(), std::sqrt(sq / n - mean * mean), 1e-9);
  EXPECT_EQ(st["min"].get<double>(), b.d.front());
  EXPECT_EQ(st["max"].get<double>(), b.d.back());
  // Type-7 quantile by its definition: 1-based position 1 + (n - 1) q.
  for (auto [key, q] : {std::pair{"q05", 0.05}, {"q50", 0.5}, {"q95", 0.95}}) {
    const double pos = (n - 1) * q;
    const size_t lo = size_t(pos);
    const double expected = b.d[lo] + (pos - double(lo)) * (b.d[lo + 1] - b.d[lo]);
    EXPECT_NEAR(st[key].get<double>(), expected, 1e-12) << key;
  }
  EXPECT_DOUBLE_EQ(st["fraction_within_tolerance"].get<double>(), double(b.within) / n);
  EXPECT_LT(b.within, b.d.size());                            // the bump is outside both bands
  EXPECT_NEAR(st["mean_sigma"].get<double>(), kSigma, 1e-7);  // float storage of 0.01

  const std::string text = j.dump();
  EXPECT_EQ(text.find("NaN"), std::string::npos);
  EXPECT_EQ(nlohmann::json::parse(text), j);
}

TEST(ReportJson, NoDeviationGivesNullStatistics) {
  Synthetic s = make_synthetic(2.0, false);
  for (float& d : s.result.combined.scalar("deviation")->values) d = float(kNaN);
  const nlohmann::json j = summary_json(s.result, s.reference, s.params);
  EXPECT_EQ(j["deviation_mm"]["count"], 0);
  EXPECT_TRUE(j["deviation_mm"]["mean"].is_null());
  EXPECT_TRUE(j["deviation_mm"]["q95"].is_null());
  EXPECT_FALSE(j["reference"].contains("chordal_tolerance_mm"));  // 0 for a cloud
  EXPECT_FALSE(j["reference"].contains("triangles"));
}

TEST(ReportJson, DefectsMatchInputs) {
  Synthetic s = make_synthetic(2.0, true);
  s.result.defects[1].defect.volume_mm3.sigma = kNaN;
  const nlohmann::json j = defects_json(s.result);
  ASSERT_EQ(j["defects"].size(), 2u);
  for (size_t k = 0; k < 2; ++k) {
    const PartDefect& pd = s.result.defects[k];
    const auto& d = j["defects"][k];
    EXPECT_EQ(d["id"], pd.defect.id);
    EXPECT_EQ(d["kind"], to_string(pd.defect.kind));
    EXPECT_EQ(d["verdict"], to_string(pd.verdict));
    for (int c = 0; c < 3; ++c) {
      EXPECT_EQ(d["centroid_mm"][c], pd.defect.centroid[c]);
      EXPECT_EQ(d["bounds_mm"]["min"][c], pd.defect.bounds.min()[c]);
      EXPECT_EQ(d["bounds_mm"]["max"][c], pd.defect.bounds.max()[c]);
    }
    EXPECT_EQ(d["area_mm2"], pd.defect.area_mm2);
    EXPECT_EQ(d["peak_deviation_mm"]["value"], pd.defect.peak_deviation.value);
    EXPECT_EQ(d["peak_deviation_mm"]["sigma"], pd.defect.peak_deviation.sigma);
    EXPECT_EQ(d["mean_deviation_mm"]["value"], pd.defect.mean_deviation.value);
    EXPECT_EQ(d["volume_mm3"]["value"], pd.defect.volume_mm3.value);
    EXPECT_EQ(d["point_count"], pd.defect.point_count);
    EXPECT_EQ(d["views"], pd.views);
    EXPECT_EQ(d["tolerance_mm"]["upper"], pd.tolerance.upper_mm);
    EXPECT_EQ(d["region"], pd.region);
  }
  EXPECT_EQ(j["defects"][0]["kind"], "bump");
  EXPECT_EQ(j["defects"][1]["verdict"], "undecided");
  EXPECT_TRUE(j["defects"][1]["volume_mm3"]["sigma"].is_null());
  ASSERT_EQ(j["view_artefacts"].size(), 1u);
  EXPECT_EQ(j["view_artefacts"][0]["id"], 3);
  EXPECT_EQ(j["view_artefacts"][0]["contradicting_views"], std::vector<int>{0});
  EXPECT_EQ(j["view_artefacts"][0]["peak_deviation_mm"]["value"], 0.12);
}

std::filesystem::path fresh_dir(const std::string& name) {
  const auto dir = std::filesystem::temp_directory_path() /
                   ("inspect3d_report_" + name + "_" + std::to_string(::getpid()));
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  return dir;
}

TEST(ReportPly, ColoursAndFieldsRoundTrip) {
  const Synthetic s = make_synthetic(1.0, true);
  ReportParams rp;
  rp.sides = 2;
  rp.picture_size_px = 64;
  rp.closeup_size_px = 32;
  const auto dir = fresh_dir("ply");
  const ReportFiles files = write_report(dir, s.result, s.reference, s.params, rp);
  const PlyContents back = read_ply(files.ply);
  const PointCloud& c = back.cloud;
  ASSERT_EQ(c.size(), s.result.combined.size());
  ASSERT_TRUE(c.has_colors());
  ASSERT_NE(c.scalar("deviation"), nullptr);
  ASSERT_NE(c.scalar("deviation_sigma"), nullptr);
  size_t bump = 0, dent = 0, grey = 0, green = 0;
  const auto& dev = s.result.combined.scalar("deviation")->values;
  for (size_t i = 0; i < c.size(); ++i) {
    const float d = c.scalar("deviation")->values[i];
    ASSERT_TRUE(std::isnan(dev[i]) ? std::isnan(d) : d == dev[i]) << i;
    // Fixture deviations: 0.3 saturates red (range 0.16), -0.2 saturates blue, the +-0.02 wave
    // is inside both bands, NaN is grey.
    const Rgb expected = std::isnan(d)             ? ColourMap::kNoDeviation
                         : d == float(kBumpHeight) ? ColourMap::kAboveEnd
                         : d == float(kDentDepth)  ? ColourMap::kBelowEnd
                                                   : ColourMap::kInside;
    ASSERT_EQ(c.colors[i], expected) << i << " deviation " << d;
    bump += expected == ColourMap::kAboveEnd, dent += expected == ColourMap::kBelowEnd;
    grey += expected == ColourMap::kNoDeviation, green += expected == ColourMap::kInside;
  }
  EXPECT_GT(bump, 20u);
  EXPECT_GT(dent, 8u);
  EXPECT_GT(grey, 50u);
  EXPECT_GT(green, 1000u);
  EXPECT_EQ(nlohmann::json::parse(read_text_file(files.summary_json))["verdict"],
            "does_not_conform");
  EXPECT_EQ(nlohmann::json::parse(read_text_file(files.defects_json))["defects"].size(), 2u);
  std::filesystem::remove_all(dir);
}

TEST(ReportParamsCheck, InvalidValuesAreInputErrors) {
  const Synthetic s = make_synthetic(2.0, true);
  const auto dir = fresh_dir("params");
  ReportParams rp;
  rp.sides = 0;
  EXPECT_THROW(write_report(dir, s.result, s.reference, s.params, rp), InputError);
  rp = {};
  rp.picture_size_px = 8;
  EXPECT_THROW(write_report(dir, s.result, s.reference, s.params, rp), InputError);
  rp = {};
  rp.histogram_bins = 2;
  EXPECT_THROW(write_report(dir, s.result, s.reference, s.params, rp), InputError);
  EXPECT_TRUE(std::filesystem::is_empty(dir));  // nothing written before the checks pass
  EXPECT_THROW(write_report(dir / "missing", s.result, s.reference, s.params), InputError);
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace inspect3d::inspect
