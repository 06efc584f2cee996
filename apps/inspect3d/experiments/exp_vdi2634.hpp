#pragma once
// Pieces of the vdi2634 experiment (exp_vdi2634*.cpp): the rig under test, its calibration from
// simulated board captures, and the VDI/VDE 2634 Part 2 figures of one artefact scan.
#include <Eigen/Geometry>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "exp_common.hpp"
#include "inspect3d/sim/renderer.hpp"
#include "inspect3d/sim/scene.hpp"
#include "inspect3d/sl/calibration.hpp"

namespace inspect3d::cli::vdi {

/// default_rig() plus a second camera "cam1" 40.5 deg off axis on the projector's side (136 mm
/// baseline to cam0, as tests/sl/reconstruct_fixture.hpp): cam0 + projector is the
/// camera-projector rig, cam0 + cam1 (projector uncalibrated) the binocular one. `bin` > 1 bins
/// both cameras (--quick).
[[nodiscard]] Rig true_rig(int bin);

/// A calibration of the true rig from simulated board captures (sl::solve_calibration).
struct Calibration {
  std::string board;  ///< "checkerboard" or "charuco"
  sl::CalibrationResult result;
  nlohmann::json summary;  ///< errors against the truth (px, mm, deg) and RMS
};

/// Renders `poses` board poses (checkerboard: sim::board_poses; ChArUco: the same plus 3 partly
/// outside the view, as tests/sl/calibration_charuco_sim_test.cpp), detects corners in each
/// camera's white frame (sensor noise, defocus and pixel sampling of the renderer: the corner
/// noise is the detector's on a realistic image), decodes projector corners (local homographies)
/// and solves the rig.
[[nodiscard]] Calibration calibrate(const Rig& truth, sl::BoardType type, int poses,
                                    const sim::RenderSettings& render, const ExperimentOptions& o);

/// A rig to reconstruct with, and where its world frame sits in the true world.
struct RigUnderTest {
  std::string name;  ///< "exact", "checkerboard", "charuco"
  Rig rig;           ///< projector calibrated; binocular use sets calibrated = false
  /// rig world from true world: identity for the exact rig, cam0_from_world for a calibration
  /// (camera 0 is its world). Only used to find which points belong to which sphere.
  Eigen::Isometry3d rig_from_world = Eigen::Isometry3d::Identity();
};

/// One rendering of an artefact (all cameras, the true rig), reconstructed with each rig.
struct Rendered {
  std::vector<std::vector<ImageF>> frames;  ///< [camera][frame], canonical order
  std::vector<int> bits;
};
[[nodiscard]] Rendered render(const sim::Scene& scene, const Rig& truth,
                              const SequenceSpec& sequence, const sim::RenderSettings& render);

/// Points (rig world) of camera-projector (binocular = false: cam0 + projector) or binocular
/// (cam0 + cam1 matched by phase, sl::match_phase) reconstruction of `r` with `rig`. The frames
/// are lent to the in-memory capture and handed back, so `r` is unchanged on return.
[[nodiscard]] std::vector<Eigen::Vector3d> reconstruct(Rendered& r, const Rig& rig,
                                                       const SequenceSpec& sequence,
                                                       bool binocular);

/// VDI/VDE 2634-2 sphere figures on the points within `select_mm` of a sphere's true surface.
struct SphereFigures {
  size_t points = 0;
  double form_all_um = 0;  ///< P_F: range of radial residuals of the LS sphere, all points
  double form_um = 0;      ///< P_F after discarding 0.3 % of points (largest |residual|)
  double size_um = 0;      ///< P_S: fitted minus true diameter
  Eigen::Vector3d centre = Eigen::Vector3d::Zero();  ///< fitted, rig world
};
[[nodiscard]] SphereFigures sphere_figures(const std::vector<Eigen::Vector3d>& points,
                                           const Eigen::Vector3d& true_centre, double radius_mm,
                                           double select_mm);

/// Flatness F: range of residuals to the LS plane, all points and after the 0.3 % rule.
struct PlaneFigures {
  size_t points = 0;
  double flatness_all_um = 0, flatness_um = 0, rms_um = 0;
};
[[nodiscard]] PlaneFigures plane_figures(const std::vector<Eigen::Vector3d>& points);

/// Song2013 Table I (exp_plane_steps.cpp) with the camera-projector pair: a plane moved in
/// 0.1 mm steps along the projector axis, rendered with the true rig (camera 0 only) and
/// reconstructed with each rig; step errors (um) per rig. `planes` >= 2.
[[nodiscard]] nlohmann::json plane_steps(const Rig& truth, const std::vector<RigUnderTest>& rigs,
                                         const SequenceSpec& sequence,
                                         const sim::RenderSettings& render, int planes,
                                         const ExperimentOptions& o);

}  // namespace inspect3d::cli::vdi
