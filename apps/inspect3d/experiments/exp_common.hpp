#pragma once
// Shared pieces of the structured-light accuracy experiments (docs/accuracy.md): rigs, an
// in-memory scanner (simulate -> decode -> triangulate without writing a capture), least-squares
// plane and sphere fits, and small statistics.
//
// The scanner traces the scene's geometry once (sim::CaptureRenderer) and renders any number of
// pattern sequences on it, each with its own noise stream, so several pattern families and noise
// repeats of one pose cost one geometry trace.
#include <Eigen/Core>
#include <cstdint>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "experiment.hpp"
#include "inspect3d/core/pattern.hpp"
#include "inspect3d/core/rig.hpp"
#include "inspect3d/sim/renderer.hpp"
#include "inspect3d/sim/scene.hpp"
#include "inspect3d/sl/decode.hpp"
#include "inspect3d/sl/triangulation.hpp"

namespace inspect3d::cli::exp {

// ---- Rigs ------------------------------------------------------------------------------------

/// The paper's rig (Song2013 Sec. IV): core default_rig(), i.e. camera 1280x960 with a
/// 25 mm lens (f/11), projector 640x480, ~150 mm working distance, ~52x39 mm field, ~27 deg
/// between the optical axes. Sensor: 8 bits, shot + read noise (5 e-), 10 ms; projector 8 bits.
[[nodiscard]] Rig paper_rig();

/// The paper rig with every distance multiplied by `factor` (device positions, focus distances;
/// pixels and focal lengths in px unchanged), so the field of view grows by `factor` and the
/// radiance at the focus distance stays the same. factor 6: ~900 mm, ~312 x 234 mm field.
[[nodiscard]] Rig scaled_rig(double factor);

/// Camera 0 reduced to a width x height window of its sensor centred on pixel (cx, cy) of the
/// full sensor (default: the principal point): same pixel size and optics, fewer pixels.
[[nodiscard]] Rig crop_camera(const Rig& rig, int width, int height);

/// Camera 0 binned by an integer factor (coarser pixels over the same field), for --quick runs.
[[nodiscard]] Rig bin_camera(const Rig& rig, int factor);

/// A pattern family with the CLI's defaults for the rig's projector (apps/sequence_arg.hpp):
/// gray_phase 4-step 32 px + Gray, strip_edge m = 8, line_shift P = 6, multi_frequency
/// 32/256/640 px; coded axis x only (the rig's baseline is along x).
[[nodiscard]] SequenceSpec family_sequence(const std::string& family, const Rig& rig);

// ---- Scanning --------------------------------------------------------------------------------

struct ScanParams {
  /// Decoder settings; bit_depth is set from the camera.
  sl::DecodeParams decode;
  /// true: decode.sensor = the rig camera's SensorModel (exact noise for simulated captures).
  bool noise_from_rig_sensor = true;
  sl::TriangulationParams triangulation;  ///< frame World by default
};

/// One decoded and triangulated scan of camera 0.
struct Scan {
  sl::ProjectorMap map;
  PointCloud cloud;  ///< organized on the camera grid; "uncertainty" field (mm)
  sl::TriangulationStats stats;
  std::string status;  ///< empty when points were triangulated
  ImageU8 saturated;   ///< 1 where any frame of this scan reached DN max
  size_t frames = 0;   ///< frames rendered
};

/// Renders, decodes and triangulates sequences on one scene pose (camera 0 only).
class SceneScanner {
 public:
  /// `scene` and `rig` must outlive the scanner; `progress` (may be null) counts each rendering.
  SceneScanner(const sim::Scene& scene, const Rig& rig, const sim::RenderSettings& render,
               Progress* progress = nullptr);
  ~SceneScanner();
  SceneScanner(const SceneScanner&) = delete;
  SceneScanner& operator=(const SceneScanner&) = delete;

  /// Renders `sequence` with noise stream `stream` (frames get noise indices
  /// stream * 1000 + k, so different streams have independent noise) and reconstructs it.
  [[nodiscard]] Scan scan(const SequenceSpec& sequence, const ScanParams& params, int stream);
  /// The two halves of scan(): the rendered frames of camera 0 (DN, canonical order) ...
  [[nodiscard]] std::vector<ImageF> render(const SequenceSpec& sequence, int stream);
  /// ... and their decoding + triangulation (to decode one rendering with several settings).
  [[nodiscard]] Scan reconstruct(const std::vector<ImageF>& frames, const SequenceSpec& sequence,
                                 const ScanParams& params) const;
  [[nodiscard]] const sim::GroundTruthImages& ground_truth() const;
  [[nodiscard]] const Rig& rig() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
  Progress* progress_ = nullptr;
};

/// Camera-ray distance of every pixel's ground-truth point from the camera centre (mm, NaN where
/// no surface), to compare with measured points along the same pixel-centre ray.
[[nodiscard]] std::vector<double> ground_truth_range(const sim::GroundTruthImages& gt,
                                                     const PosedDevice& camera);

// ---- Fits ------------------------------------------------------------------------------------

struct PlaneFit {
  bool ok = false;
  Eigen::Vector3d normal = Eigen::Vector3d::UnitZ();  ///< unit, n.z >= 0
  Eigen::Vector3d centroid = Eigen::Vector3d::Zero();
  double rms_mm = 0.0;  ///< RMS orthogonal residual of the inliers
  size_t inliers = 0;
  [[nodiscard]] double offset() const { return normal.dot(centroid); }  ///< n . x = offset
  [[nodiscard]] double signed_distance(const Eigen::Vector3d& p) const {
    return normal.dot(p - centroid);
  }
};

/// Total least squares (smallest eigenvector of the scatter matrix), then `trim_iterations`
/// refits without points farther than trim_sigmas robust sigmas (1.4826 MAD) from the plane.
[[nodiscard]] PlaneFit fit_plane(const std::vector<Eigen::Vector3d>& points,
                                 int trim_iterations = 3, double trim_sigmas = 4.0);

struct SphereFit {
  bool ok = false;
  Eigen::Vector3d centre = Eigen::Vector3d::Zero();
  double radius_mm = 0.0;
  double rms_mm = 0.0;  ///< RMS of |p - c| - r over the inliers
  size_t inliers = 0;
};

/// Algebraic fit (|p|^2 = 2 c.p + k, linear least squares) refined by Gauss-Newton on the
/// geometric residual |p - c| - r, with the same trimming as fit_plane.
/// radius_mm set: only the centre is fitted (a known design radius, e.g. a solder ball's).
[[nodiscard]] SphereFit fit_sphere(const std::vector<Eigen::Vector3d>& points,
                                   int trim_iterations = 3, double trim_sigmas = 4.0,
                                   std::optional<double> radius_mm = std::nullopt);

/// Valid points of an organized cloud (double precision), optionally only where mask[i] != 0.
[[nodiscard]] std::vector<Eigen::Vector3d> cloud_points(
    const PointCloud& cloud, const std::vector<std::uint8_t>* mask = nullptr);

// ---- Statistics ------------------------------------------------------------------------------

struct Summary {
  size_t n = 0;
  double mean = 0, stddev = 0, rms = 0, mean_abs = 0, max_abs = 0, median_abs = 0;
};
[[nodiscard]] Summary summarize(const std::vector<double>& values);
/// {"n", "mean<suffix>", "std<suffix>", ...} with values multiplied by `scale` (e.g. 1000 for um).
[[nodiscard]] nlohmann::json summary_json(const Summary& s, const std::string& suffix,
                                          double scale);

/// The noise and rendering settings of a run, for the JSON record: sensor (bits, exposure,
/// responsivity, full well, read noise, shot noise, white-level signal in e- and DN), projector
/// bits and contrast, ambient, rays per pixel, defocus.
[[nodiscard]] nlohmann::json noise_settings_json(const Rig& rig, const sim::RenderSettings& render);

/// Prints `text` to options.log when set.
void log_line(const ExperimentOptions& options, const std::string& text);

/// Rounds to `digits` decimals for readable JSON (NaN stays NaN, dumped as null).
[[nodiscard]] double round_to(double value, int digits);

}  // namespace inspect3d::cli::exp
