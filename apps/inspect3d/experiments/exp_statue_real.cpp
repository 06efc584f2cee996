// Experiment statue_real: the GSoC 2015 statue capture (shared/data README sec. 1; manifest
// data/real/statue): 2 cameras, OpenCV GrayCodePattern 1280x800 (42 pos/neg frames + white +
// black). Per camera: our decode's valid pixels with the default thresholds and with OpenCV's
// (whiteThreshold 5: |I - I_inv| >= 5 for every bit; blackThreshold 40: |white - black| > 40),
// and the per-pixel agreement with OpenCV's own decoder (GrayCodePattern::getProjPixel behind
// its shadow mask) over every pixel (--quick: every other pixel of every other row), plus
// informational decode times. The same oracle as tests/sl/real_gray_decode_test.cpp. Then the
// camera-camera reconstruction (the projector is not calibrated): points, epipolar residuals and
// depth range at cells of 1 and 2 projector px.
#include <algorithm>
#include <cmath>
#include <limits>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/structured_light.hpp>

#include "exp_common.hpp"
#include "exp_real_data.hpp"
#include "experiment.hpp"
#include "inspect3d/core/capture.hpp"
#include "inspect3d/core/error.hpp"
#include "inspect3d/core/format.hpp"
#include "inspect3d/sl/decode.hpp"
#include "inspect3d/sl/reconstruct.hpp"

namespace inspect3d::cli {

namespace {

namespace fs = std::filesystem;
using nlohmann::json;
using Clock = std::chrono::steady_clock;

/// OpenCV GrayCodePattern defaults (structured_light/src/graycodepattern.cpp).
constexpr int kOpenCvWhiteThreshold = 5, kOpenCvBlackThreshold = 40;

/// One camera's frames as OpenCV's sample reads them (IMREAD_GRAYSCALE).
struct CvFrames {
  std::vector<cv::Mat> patterns;  ///< the 42 code frames in sequence order
  cv::Mat white, black;
};

CvFrames read_cv_frames(const Capture& cap, size_t cam) {
  const CaptureManifest& m = cap.manifest;
  CvFrames f;
  for (size_t i = 0; i < m.frames.size(); ++i) {
    const fs::path file = cap.dir / m.cameras[cam].files.at(i);
    const cv::Mat img = cv::imread(file.string(), cv::IMREAD_GRAYSCALE);
    if (img.empty()) throw InputError(file.string() + ": cannot read");
    const std::string& role = m.frames[i].role;
    (role == "white" ? f.white : role == "black" ? f.black : f.patterns.emplace_back()) = img;
  }
  if (f.white.empty() || f.black.empty())
    throw InputError(cap.dir.string() + "/manifest.json: frames: no white/black reference");
  return f;
}

/// OpenCV's decode of the sampled pixels (every `step`-th of every `step`-th row).
struct CvDecode {
  int step = 1;
  size_t sampled = 0, valid = 0;
  std::vector<std::uint8_t> ok;  ///< per sampled pixel, row-major over the sampled grid
  std::vector<cv::Point> proj;
  double ms = 0.0;
};

CvDecode opencv_decode(const CvFrames& f, const SequenceSpec& seq, int step) {
  cv::structured_light::GrayCodePattern::Params gp;
  gp.width = seq.projector_width;
  gp.height = seq.projector_height;
  const auto gc = cv::structured_light::GrayCodePattern::create(gp);
  gc->setWhiteThreshold(kOpenCvWhiteThreshold);
  gc->setBlackThreshold(kOpenCvBlackThreshold);
  CvDecode d;
  d.step = step;
  const Clock::time_point start = Clock::now();
  for (int y = 0; y < f.white.rows; y += step)
    for (int x = 0; x < f.white.cols; x += step) {
      cv::Point pp(-1, -1);
      // OpenCV's shadow mask (computeShadowMasks): |white - black| > blackThreshold; then
      // getProjPixel returns true on error (a weak bit or a code outside the projector).
      const bool lit =
          std::abs(f.white.at<uchar>(y, x) - f.black.at<uchar>(y, x)) > kOpenCvBlackThreshold;
      const bool ok = lit && !gc->getProjPixel(f.patterns, x, y, pp);
      d.ok.push_back(ok);
      d.proj.push_back(pp);
      d.valid += ok;
    }
  d.ms = exp::elapsed_ms(start);
  d.sampled = d.ok.size();
  return d;
}

json agreement_json(const sl::ProjectorMap& m, const CvDecode& cv) {
  size_t both = 0, only_ours = 0, only_cv = 0, differ = 0, i = 0;
  for (int y = 0; y < m.height; y += cv.step)
    for (int x = 0; x < m.width; x += cv.step, ++i) {
      const bool ours = m.valid(x, y) != 0, theirs = cv.ok[i] != 0;
      both += ours && theirs;
      only_ours += ours && !theirs;
      only_cv += theirs && !ours;
      if (ours && theirs)
        differ += m.up(x, y) != static_cast<float>(cv.proj[i].x) ||
                  m.vp(x, y) != static_cast<float>(cv.proj[i].y);
    }
  return {{"both_valid", both},
          {"only_ours", only_ours},
          {"only_opencv", only_cv},
          {"both_valid_differ_up_vp", differ}};
}

struct TimedDecode {
  sl::ProjectorMap map;
  double best_ms = std::numeric_limits<double>::infinity();
};

// Best of `repeats` (the first run pays page faults of the fresh buffers).
TimedDecode timed_decode(const Capture& cap, size_t cam, const sl::DecodeParams& p, int repeats) {
  TimedDecode t;
  for (int r = 0; r < repeats; ++r) {
    const Clock::time_point start = Clock::now();
    t.map = sl::decode(cap.frames[cam], cap.manifest.sequence, p);
    t.best_ms = std::min(t.best_ms, exp::elapsed_ms(start));
  }
  return t;
}

json run_camera(const Capture& cap, size_t cam, const ExperimentOptions& o) {
  const std::string& name = cap.manifest.rig.cameras[cam].name;
  exp::log_line(o, "statue " + name + ": decoding (ours, default and OpenCV thresholds)...");
  const sl::ReconstructParams defaults;
  sl::DecodeParams def = sl::decode_params_for(cap, cam, defaults);
  sl::DecodeParams eq = def;
  eq.gray_min_diff_dn = kOpenCvWhiteThreshold;         // reject |I - I_inv| < 5
  eq.min_modulation_dn = kOpenCvBlackThreshold + 0.5;  // keep white - black > 40 (integer DN)
  const TimedDecode ours_def = timed_decode(cap, cam, def, 1);
  const TimedDecode ours_eq = timed_decode(cap, cam, eq, 3);
  sl::DecodeParams eq1 = eq;
  eq1.threads = 1;
  const TimedDecode ours_eq1 = timed_decode(cap, cam, eq1, o.quick ? 1 : 3);
  exp::log_line(o, "statue " + name + ": OpenCV getProjPixel over the image (slow)...");
  const CvDecode cv =
      opencv_decode(read_cv_frames(cap, cam), cap.manifest.sequence, o.quick ? 2 : 1);
  json j = {
      {"camera", name},
      {"pixels", static_cast<size_t>(ours_def.map.width) * ours_def.map.height},
      {"ours_default_valid", ours_def.map.count_valid()},
      {"ours_default_params",
       {{"min_modulation_dn", def.min_modulation_dn}, {"gray_min_diff_dn", def.gray_min_diff_dn}}},
      {"ours_opencv_thresholds_valid", ours_eq.map.count_valid()},
      {"opencv_sample_step_px", cv.step},
      {"opencv_sampled_pixels", cv.sampled},
      {"opencv_valid_sampled", cv.valid},
      {"agreement_opencv_thresholds", agreement_json(ours_eq.map, cv)},
      {"agreement_default_params", agreement_json(ours_def.map, cv)},
      {"timing",
       {{"ours_decode_ms", exp::round_to(ours_eq.best_ms, 1)},
        {"ours_decode_1thread_ms", exp::round_to(ours_eq1.best_ms, 1)},
        {"opencv_decode_1thread_ms", exp::round_to(cv.ms, 1)}}}};
  return j;
}

// Depth (world z = pattern_cam2's optical axis, the manifest's world frame) quantiles, mm.
json depth_json(const PointCloud& cloud) {
  std::vector<double> z;
  for (size_t i = 0; i < cloud.size(); ++i)
    if (cloud.is_valid(i)) z.push_back(cloud.positions[i].z());
  std::sort(z.begin(), z.end());
  if (z.empty()) return nullptr;
  auto q = [&](double f) { return exp::round_to(z[static_cast<size_t>(f * (z.size() - 1))], 1); };
  return {{"min", q(0.0)}, {"p01", q(0.01)}, {"median", q(0.5)}, {"p99", q(0.99)}, {"max", q(1.0)}};
}

// Camera-camera reconstruction through the decoded codes (sl/code_match.hpp), default params but
// the cell size. README sec. 1: median epipolar distance 7.6 px with the manifest's (swapped)
// camera assignment, 74 px with the other; depths 1.9-2.8 m.
json camera_camera(const Capture& cap, double cell_px, const ExperimentOptions& o) {
  exp::log_line(o, "statue: camera-camera matching, cell " + format_number(cell_px) + " px...");
  sl::ReconstructParams p;
  p.code_match.cell_px = cell_px;
  const Clock::time_point start = Clock::now();
  const sl::ReconstructResult r = sl::reconstruct(cap, p);
  const double ms = exp::elapsed_ms(start);
  const sl::CameraCloud& c = r.cameras.at(0);
  const sl::CodeMatchStats& m = c.matching;
  return {{"pair", c.camera + "+" + c.partner},
          {"cell_px", cell_px},
          {"status", c.status},
          {"points", m.matched},
          {"cells_a", m.cells_a},
          {"cells_b", m.cells_b},
          {"common_cells", m.common_cells},
          {"rejected_epipolar", m.rejected_epipolar},
          {"max_epipolar_px", p.code_match.max_epipolar_px},
          {"residual_median_px", exp::round_to(m.residual_median_px, 2)},
          {"residual_p90_px", exp::round_to(m.residual_p90_px, 2)},
          {"inlier_residual_median_px", exp::round_to(m.inlier_residual_median_px, 2)},
          {"inlier_residual_p90_px", exp::round_to(m.inlier_residual_p90_px, 2)},
          {"depth_mm", depth_json(c.cloud)},
          {"reconstruct_ms", exp::round_to(ms, 1)}};
}

json run_statue_real(const ExperimentOptions& o) {
  const fs::path dir = exp::real_capture_dir(o, "statue");
  exp::log_line(o, "loading " + dir.string() + "...");
  const Capture cap = load_capture(dir);
  if (cap.manifest.sequence.family != "gray_code")
    throw InputError(dir.string() + "/manifest.json: sequence.family is not gray_code");
  json result;
  result["capture"] = dir.string();
  result["cameras"] = json::array();
  for (size_t c = 0; c < cap.frames.size(); ++c) result["cameras"].push_back(run_camera(cap, c, o));
  result["projector_calibrated"] = cap.manifest.rig.projector.calibrated;
  result["camera_camera"] = json::array();
  for (double cell_px : {1.0, 2.0})
    result["camera_camera"].push_back(camera_camera(cap, cell_px, o));
  result["timing_note"] =
      "ours: best of 3 (1 with --quick), frames in memory; opencv: one serial getProjPixel pass "
      "over the sampled pixels behind its shadow mask, as GrayCodePattern::decode does";
  return result;
}

}  // namespace

Experiment statue_real_experiment() {
  return {"statue_real",
          "Real statue set (2 cams, Gray code): our decode vs OpenCV GrayCodePattern per pixel",
          run_statue_real};
}

}  // namespace inspect3d::cli
