// Experiment calibration_real: calibrates the two real data sets of shared/data (procam-calibration
// and SLStudio, README sections 2 and 3) from the repo's manifests (data/real/...) with the
// upstream recipes and compares with the references: the README's re-runs of the upstream code
// and, for SLStudio, the shipped calibration.xml.
#include <cmath>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>
#include <ostream>

#include "experiment.hpp"
#include "inspect3d/core/error.hpp"
#include "inspect3d/sl/calibration_capture.hpp"

namespace inspect3d::cli {

namespace {

namespace fs = std::filesystem;
using nlohmann::json;

/// Reference numbers of one calibration (NaN = not stated).
struct Reference {
  std::string source;
  double cam_rms = NAN, proj_rms = NAN, stereo_rms = NAN;
  double cam_fx = NAN, cam_fy = NAN, cam_cx = NAN, cam_cy = NAN;
  double proj_fx = NAN, proj_fy = NAN, proj_cx = NAN, proj_cy = NAN;
  Eigen::Vector3d t_mm = Eigen::Vector3d::Constant(NAN);
};

// The repo's data/real (data_paths.hpp: the checkout above the executable or beside shared/).
fs::path find_real_manifests(const ExperimentOptions& o) {
  return real_capture_dir(o.data, o.executable, "procam-calibration/capture_0",
                          "experiment calibration_real")
      .parent_path()
      .parent_path();
}

void add_diff(json& d, const char* key, double got, double want) {
  if (!std::isnan(want)) d[key] = got - want;
}

json compare(const sl::CalibrationResult& r, const Reference& ref) {
  const auto& c = r.rig.cameras[0].device.model.K;
  const auto& p = r.rig.projector.device.model.K;
  json d = {{"source", ref.source}};
  add_diff(d, "camera_rms_px", r.cameras[0].rms_px, ref.cam_rms);
  add_diff(d, "projector_rms_px", r.projector->rms_px, ref.proj_rms);
  add_diff(d, "stereo_rms_px", r.projector_stereo->rms_px, ref.stereo_rms);
  add_diff(d, "camera_fx_px", c(0, 0), ref.cam_fx);
  add_diff(d, "camera_fy_px", c(1, 1), ref.cam_fy);
  add_diff(d, "camera_cx_px", c(0, 2), ref.cam_cx);
  add_diff(d, "camera_cy_px", c(1, 2), ref.cam_cy);
  add_diff(d, "projector_fx_px", p(0, 0), ref.proj_fx);
  add_diff(d, "projector_fy_px", p(1, 1), ref.proj_fy);
  add_diff(d, "projector_cx_px", p(0, 2), ref.proj_cx);
  add_diff(d, "projector_cy_px", p(1, 2), ref.proj_cy);
  const Eigen::Vector3d dt = r.rig.projector.device.dev_from_world.translation() - ref.t_mm;
  if (dt.allFinite()) d["t_mm"] = {dt.x(), dt.y(), dt.z()}, d["t_error_mm"] = dt.norm();
  return d;
}

Reference procam_rerun() {
  Reference r;
  r.source = "shared/data README sec. 3: calibrate.py re-run on the 4 shipped captures";
  r.cam_rms = 0.342, r.proj_rms = 0.241, r.stereo_rms = 0.3627;
  r.cam_fx = 3445.8, r.cam_fy = 3442.2, r.cam_cx = 584.6, r.cam_cy = 512.7;
  r.proj_fx = 1930.6, r.proj_fy = 1919.9, r.proj_cx = 453.0, r.proj_cy = 730.0;
  r.t_mm = {89.82, -639.31, -155.70};
  return r;
}

// tests/sl/calibration_procam_reference.py: the upstream algorithm with OpenCV's decoder, correct
// image sizes, Levenberg-Marquardt run to convergence (the README's figures stopped after 30).
Reference procam_converged() {
  Reference r;
  r.source = "tests/sl/calibration_procam_reference.py: upstream algorithm, solver converged";
  r.cam_rms = 0.3420, r.proj_rms = 0.2170, r.stereo_rms = 0.3371;
  r.cam_fx = 3445.78, r.cam_fy = 3442.16, r.cam_cx = 584.63, r.cam_cy = 512.68;
  r.proj_fx = 1892.46, r.proj_fy = 1888.85, r.proj_cx = 486.90, r.proj_cy = 837.08;
  r.t_mm = {94.48, -628.20, -228.43};
  return r;
}

Reference slstudio_rerun() {
  Reference r;
  r.source = "shared/data README sec. 2: 2015 recipe re-run, poses 1, 3, 4, 5, 6";
  r.cam_rms = 0.325, r.proj_rms = 0.351, r.stereo_rms = 0.377;
  r.cam_fx = r.cam_fy = 2203.8;
  r.proj_fx = r.proj_fy = 2607.0, r.proj_cx = 850.5, r.proj_cy = 1114.4;
  r.t_mm = {-145.1, -36.4, 70.8};
  return r;
}

// SLStudio's own calibration.xml (OpenCV FileStorage, float32).
Reference slstudio_upstream(const fs::path& xml) {
  cv::FileStorage fs(xml.string(), cv::FileStorage::READ);
  if (!fs.isOpened()) throw InputError(xml.string() + ": cannot read");
  cv::Mat Kc, Kp, Tp;
  fs["Kc"] >> Kc, fs["Kp"] >> Kp, fs["Tp"] >> Tp;
  if (Kc.total() != 9 || Kp.total() != 9 || Tp.total() != 3)
    throw InputError(xml.string() + ": Kc, Kp or Tp missing or malformed");
  Kc.convertTo(Kc, CV_64F), Kp.convertTo(Kp, CV_64F), Tp.convertTo(Tp, CV_64F);
  Reference r;
  r.source = "SLStudio calibration.xml (upstream, 2015 code)";
  r.cam_rms = static_cast<double>(fs["cam_error"]);
  r.proj_rms = static_cast<double>(fs["proj_error"]);
  r.stereo_rms = static_cast<double>(fs["stereo_error"]);
  r.cam_fx = Kc.at<double>(0, 0), r.cam_fy = Kc.at<double>(1, 1);
  r.cam_cx = Kc.at<double>(0, 2), r.cam_cy = Kc.at<double>(1, 2);
  r.proj_fx = Kp.at<double>(0, 0), r.proj_fy = Kp.at<double>(1, 1);
  r.proj_cx = Kp.at<double>(0, 2), r.proj_cy = Kp.at<double>(1, 2);
  r.t_mm = {Tp.at<double>(0), Tp.at<double>(1), Tp.at<double>(2)};
  return r;
}

json run_set(const fs::path& root, const std::string& set, const std::vector<std::string>& poses,
             const sl::CaptureCalibrationParams& params, const std::vector<Reference>& refs,
             std::ostream* log) {
  std::vector<fs::path> dirs;
  for (const auto& p : poses) dirs.push_back(root / set / p);
  if (log) *log << "calibrating " << set << " (" << poses.size() << " poses)...\n" << std::flush;
  const sl::CalibrationResult r = sl::calibrate_captures(dirs, params);
  json out = sl::calibration_summary_json(r);
  out["comparisons"] = json::array();
  for (const auto& ref : refs) out["comparisons"].push_back(compare(r, ref));
  if (log)
    *log << "  " << set << ": camera rms " << r.cameras[0].rms_px << " px, projector rms "
         << r.projector->rms_px << " px, stereo rms " << r.projector_stereo->rms_px << " px\n";
  return out;
}

json run_calibration_real(const ExperimentOptions& o) {
  const fs::path root = find_real_manifests(o);
  json result;
  sl::CaptureCalibrationParams procam = sl::procam_recipe();
  procam.solve.board = {9, 7, 75.0};
  result["procam"] =
      run_set(root, "procam-calibration", {"capture_0", "capture_1", "capture_2", "capture_4"},
              procam, {procam_rerun(), procam_converged()}, o.log);
  sl::CaptureCalibrationParams slstudio = sl::slstudio_recipe();
  slstudio.solve.board = {13, 9, 10.0};
  const fs::path xml = data_file(o.data, "structured-light/slstudio/calibration/calibration.xml",
                                 "experiment calibration_real");
  result["slstudio"] =
      run_set(root, "slstudio-calibration", {"calseq1", "calseq3", "calseq4", "calseq5", "calseq6"},
              slstudio, {slstudio_rerun(), slstudio_upstream(xml)}, o.log);
  return result;
}

}  // namespace

Experiment calibration_real_experiment() {
  return {"calibration_real",
          "Calibrate the real procam and SLStudio sets; compare with the upstream references",
          run_calibration_real};
}

}  // namespace inspect3d::cli
