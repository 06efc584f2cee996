// The rig file of estimated values with their uncertainties, and the calibration run that makes
// it (sl/calibration_report.hpp).
#include <nlohmann/json.hpp>

#include "calibration_checks.hpp"
#include "inspect3d/core/error.hpp"
#include "inspect3d/core/json_util.hpp"
#include "inspect3d/sl/calibration_report.hpp"

namespace inspect3d::sl {

namespace fs = std::filesystem;
using nlohmann::json;

namespace {

json geometry(const PosedDevice& d) {
  return {{"width", d.model.width},
          {"height", d.model.height},
          {"K", json_util::to_json(d.model.K)},
          {"distortion", d.model.distortion},
          {"R", json_util::to_json(Eigen::Matrix3d(d.dev_from_world.linear()))},
          {"t", json_util::to_json(Eigen::Vector3d(d.dev_from_world.translation()))}};
}

json intrinsics_json(const DeviceCalibration& d, const IntrinsicsUncertainty* uncertainty) {
  static const IntrinsicsUncertainty none;
  const IntrinsicsUncertainty& u = uncertainty ? *uncertainty : none;
  json params = json::object();
  for (const ParameterSigma& p : u.parameters)
    params[p.name] = {{"value", p.value}, {"sigma", p.sigma}};
  json views = json::array();
  for (size_t v = 0; v < d.view_rms_px.size(); ++v)
    views.push_back(
        {{"pose", v < u.view_names.size() ? u.view_names[v] : ""}, {"rms_px", d.view_rms_px[v]}});
  json out = {
      {"rms_px", d.rms_px}, {"views", d.views}, {"points", d.points}, {"view_rms_px", views}};
  if (!uncertainty) return out;
  out["residual_sigma_px"] = u.residual_sigma_px;
  out["estimated"] = params;
  return out;
}

json extrinsics_json(const std::string& from, const StereoCalibration& s,
                     const ExtrinsicsUncertainty* u) {
  json out = {{"from", from}, {"rms_px", s.rms_px}, {"views", s.views}};
  if (!u) return out;
  out["sigma_rotation_rad"] = {u->rotation_rad.x(), u->rotation_rad.y(), u->rotation_rad.z()};
  out["sigma_t_mm"] = {u->translation_mm.x(), u->translation_mm.y(), u->translation_mm.z()};
  out["residual_sigma_px"] = u->residual_sigma_px;
  return out;
}

}  // namespace

CalibrationRun calibrate_captures_with_uncertainty(const std::vector<fs::path>& dirs,
                                                   const CaptureCalibrationParams& params,
                                                   const std::function<void(int, int)>& progress) {
  Rig nominal;
  const std::vector<PoseObservations> poses =
      detail::observe_poses(dirs, params, nominal, progress);
  CalibrationRun run;
  run.result = solve_calibration(poses, nominal, params.solve);
  try {
    run.uncertainty = rig_uncertainty(poses, run.result, params.solve);
  } catch (const Error& e) {
    run.uncertainty = {};
    run.uncertainty_status = e.what();
  }
  return run;
}

json calibrated_rig_json(const CalibrationRun& run) {
  const CalibrationResult& r = run.result;
  const RigUncertainty& u = run.uncertainty;
  auto at = [](const auto& v, size_t i) { return i < v.size() ? &v[i] : nullptr; };
  json j;
  j["units"] = "mm";
  j["cameras"] = json::array();
  for (size_t c = 0; c < r.rig.cameras.size(); ++c) {
    json cj = geometry(r.rig.cameras[c].device);
    cj["name"] = r.rig.cameras[c].name;
    cj["calibration"] = intrinsics_json(r.cameras[c], at(u.cameras, c));
    if (c >= 1 && c - 1 < r.camera_stereo.size())
      cj["calibration"]["pose"] = extrinsics_json(r.rig.cameras[0].name, r.camera_stereo[c - 1],
                                                  at(u.camera_stereo, c - 1));
    j["cameras"].push_back(cj);
  }
  const RigProjector& p = r.rig.projector;
  if (r.projector && r.projector_stereo) {
    json pj = geometry(p.device);
    pj["name"] = p.name;
    pj["calibration"] = intrinsics_json(*r.projector, u.projector ? &*u.projector : nullptr);
    pj["calibration"]["pose"] =
        extrinsics_json(r.rig.cameras[0].name, *r.projector_stereo,
                        u.projector_stereo ? &*u.projector_stereo : nullptr);
    j["projector"] = pj;
  } else {  // not estimated here: only its size is a fact
    j["projector"] = {{"name", p.name},
                      {"calibrated", false},
                      {"width", p.device.model.width},
                      {"height", p.device.model.height}};
  }
  j["calibration"] = {{"used_poses", r.used_poses}, {"skipped_poses", r.skipped_poses}};
  if (!run.uncertainty_status.empty())
    j["calibration"]["uncertainty_status"] = run.uncertainty_status;
  return j;
}

}  // namespace inspect3d::sl
