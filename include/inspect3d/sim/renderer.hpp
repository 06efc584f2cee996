#pragma once
// The virtual structured-light scanner: renders the camera frames of a pattern sequence projected
// onto a Scene, with exact ground truth. It is the project's test oracle.
//
// Model (per camera ray sample; all radiances in the unit of docs/capture-format.md section 2.1,
// where 1 = a white projector pixel on an albedo-1 Lambertian surface facing the projector at
// the projector's focus distance):
//  1. Camera rays: `rays_per_pixel` stratified jittered samples per pixel (a cols x rows grid of
//     strata, cols = the largest divisor of the count <= its square root; one uniform sample per
//     stratum), or the pixel centre alone when it is 1. Lens distortion is inverted exactly at
//     pixel centres and interpolated bilinearly between them for sub-pixel offsets (the
//     interpolation error is ~1e-5 px for realistic lenses).
//  2. Geometry (Raycaster): Embree hit refined in double; normal = geometric (triangles) or
//     analytic (spheres), turned towards the camera (surfaces are two-sided).
//  3. Projector: a point light at its centre with uniform intensity per pixel value (no cos^3
//     off-axis falloff), inverse-square falloff normalized at s = projector.lens.focus_distance_mm:
//        E = brightness * (black_level + (1 - black_level) * P(up, vp)) * (s / r)^2 * cos(theta_i)
//     P = the frame rendered at projector resolution with projector.bits quantization
//     (render_frame), bilinearly interpolated at the continuous (up, vp) = the hit point projected
//     through the projector's distortion (PosedDevice::project_world), edge texels replicated in
//     the outer half pixel. A point is lit when it projects into [-0.5, W-0.5] x [-0.5, H-0.5],
//     faces the projector (cos(theta_i) > 0) and the segment to the projector centre is free
//     (Embree occlusion query). Unlit points get ambient only.
//  4. Reflectance: L = E * (albedo_eff + pi f_s) + ambient * albedo_eff, with
//     albedo_eff = albedo * texture and f_s the normalized Blinn-Phong lobe of Material.
//  5. Samples are averaged per pixel. Geometry, lighting and shadows are traced once per capture;
//     every frame of the sequence reuses them, so a frame only samples its pattern.
//  6. Defocus (thin lens, c = A f |d - s| / (d (s - f)), A = f / N, in pixels via pixel_pitch_mm;
//     f_number 0 = sharp). A uniform blur disk of diameter c is replaced by a Gaussian of the
//     same second moment, sigma = c / 4.
//     - Projector: the irradiance at a point at projector depth d is the frame convolved with the
//       projector's blur disk at d (the DMD pixels whose light reaches it), so each sample reads
//       the frame pre-blurred at its own sigma (a ladder of blurred frames, interpolated). This
//       is exact up to the Gaussian shape and ignores partial occlusion of the projector aperture.
//     - Camera: the radiance image is blurred with the sigma of each pixel's centre depth
//       (gather approximation, same ladder): exact for locally constant depth; at depth edges a
//       sharp background next to a blurred foreground does not receive the foreground's spill.
//  7. Sensor: SensorModel (sensor.hpp), noise streams seeded per (seed, camera, frame, row).
// Ground truth comes from the pixel-centre ray of each pixel (traced separately when
// rays_per_pixel > 1): depth = z in the camera frame, world XYZ, the true (up, vp) of that point
// and mask = hit and lit.
#include <cstdint>
#include <filesystem>
#include <memory>
#include <nlohmann/json_fwd.hpp>
#include <string>
#include <vector>

#include "inspect3d/core/image.hpp"
#include "inspect3d/core/pattern.hpp"
#include "inspect3d/core/rig.hpp"
#include "inspect3d/sim/bulk_allocator.hpp"
#include "inspect3d/sim/scene.hpp"

namespace inspect3d::sim {

struct RenderSettings {
  int rays_per_pixel = 4;      ///< stratified jittered camera samples per pixel; 1 = centre only
  std::uint64_t seed = 1;      ///< sub-pixel jitter and sensor noise
  int threads = 0;             ///< worker threads; 0 = all available
  bool noise = true;           ///< shot and read noise (SensorModel::shot_noise also gates shot)
  bool blur = true;            ///< camera and projector defocus (where lens f_number > 0)
  bool gamma = true;           ///< apply SensorModel::gamma; false = linear response
  bool keep_radiance = false;  ///< also return the pre-sensor radiance images
  /// Widest Embree ISA for the geometry pass (RaycasterOptions::isa: "" = INSPECT3D_EMBREE_ISA
  /// or the CPU's widest). Frames do not depend on it (tests/sim/embree_isa_test.cpp).
  std::string embree_isa;
};

[[nodiscard]] nlohmann::json render_settings_to_json(const RenderSettings& s);

/// Ground truth of one camera at pixel centres, row-major. Doubles in memory; the capture
/// writer stores float32 (docs/capture-format.md section 4).
struct GroundTruthImages {
  int width = 0, height = 0;
  BulkVector<double> depth;    ///< z in the camera frame, mm; NaN = no surface
  BulkVector<double> xyz;      ///< 3 per pixel, world mm; NaN = no surface
  BulkVector<double> proj_uv;  ///< 2 per pixel, true (up, vp); NaN = no surface or behind
  ImageU8 mask;                ///< 255 = surface hit and lit by the projector
};

struct CameraRender {
  std::string camera;
  int bits = 8;                  ///< significant bits of `frames`
  std::vector<ImageU16> frames;  ///< DN, one per frame (8-bit values for bits 8)
  std::vector<ImageF> radiance;  ///< pre-sensor radiance per frame, if keep_radiance
  GroundTruthImages ground_truth;
};

struct RenderResult {
  std::vector<CameraRender> cameras;  ///< same order as rig.cameras
  std::uint64_t camera_rays = 0;      ///< primary rays traced (samples + ground-truth rays)
  std::uint64_t shadow_rays = 0;      ///< projector occlusion queries
};

/// Traces the geometry of every camera once, then renders frames on request. Use it to render
/// long sequences frame by frame; render_capture is the one-call form.
class CaptureRenderer {
 public:
  /// Throws InputError when the rig has no camera or a sensor/projector setting is invalid.
  /// `scene` and `rig` must outlive the renderer.
  CaptureRenderer(const Scene& scene, const Rig& rig, const RenderSettings& settings);
  ~CaptureRenderer();
  CaptureRenderer(const CaptureRenderer&) = delete;
  CaptureRenderer& operator=(const CaptureRenderer&) = delete;

  /// Frame `frame_index` (which seeds its noise) of every camera: DN and, if keep_radiance,
  /// radiance. Appends to result.cameras[c].frames / .radiance.
  void render_frame(int frame_index, const FrameSpec& frame, RenderResult& result) const;
  /// An empty result with camera names, bit depths and ground truth filled in.
  [[nodiscard]] RenderResult start_result() const;
  [[nodiscard]] std::uint64_t camera_rays() const;
  [[nodiscard]] std::uint64_t shadow_rays() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

/// Renders every frame for every camera.
[[nodiscard]] RenderResult render_capture(const Scene& scene, const Rig& rig,
                                          const std::vector<FrameSpec>& frames,
                                          const RenderSettings& settings);

/// Renders the sequence and writes a capture directory (docs/capture-format.md section 4):
/// manifest.json (info: render settings, scene name and scene.truth_json), cam<i>/frame_NNN.png,
/// gt/<cam>_depth.npy, _xyz.npy, _proj_uv.npy, _mask.png and gt/scene.ply. The directory is
/// written atomically (an existing one is replaced only once the new one is complete). Throws
/// InputError when the sequence's projector size differs from the rig's projector.
void write_capture(const std::filesystem::path& dir, const Scene& scene, const Rig& rig,
                   const SequenceSpec& sequence, const RenderSettings& settings);

}  // namespace inspect3d::sim
