#pragma once
// A capture on disk: a directory with manifest.json (rig, pattern sequence, per-camera ordered
// frame files, optional ground truth) and 8- or 16-bit PNG frames. Format: docs/capture-format.md.
#include <filesystem>
#include <map>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "inspect3d/core/image.hpp"
#include "inspect3d/core/pattern.hpp"
#include "inspect3d/core/rig.hpp"

namespace inspect3d {

/// Ground-truth files of one camera (paths relative to the capture directory; empty = absent).
struct CameraGroundTruth {
  std::string depth;    ///< .npy float32 HxW, z in camera frame (mm), NaN where no surface
  std::string xyz;      ///< .npy float32 HxWx3, world XYZ (mm) of the surface at pixel centre
  std::string proj_uv;  ///< .npy float32 HxWx2, true projector (up, vp) at pixel centre
  std::string mask;     ///< PNG 8-bit: 255 = surface visible from camera and lit by projector
};

struct CameraFrames {
  std::string camera;              ///< name of a rig camera
  int bit_depth = 8;               ///< significant bits in the PNGs (8, 10, 12 or 16)
  std::vector<std::string> files;  ///< one per sequence frame, relative to the capture dir
  CameraGroundTruth ground_truth;
};

struct CaptureManifest {
  Rig rig;
  SequenceSpec sequence;
  std::vector<FrameSpec> frames;      ///< formulas as stated in the manifest
  std::vector<CameraFrames> cameras;  ///< same order as rig.cameras
  std::string scene_mesh;             ///< optional ground-truth mesh (PLY, world frame)
  nlohmann::json extra;               ///< optional free-form "info" object (simulator settings)
};

[[nodiscard]] nlohmann::json manifest_to_json(const CaptureManifest& m);
/// Validates structure, rig, sequence (frames must equal make_frames(sequence)), camera names.
[[nodiscard]] CaptureManifest manifest_from_json(const nlohmann::json& j, const std::string& where);

/// A loaded capture: manifest + frames as float DN (not normalized), one vector per camera.
struct Capture {
  std::filesystem::path dir;
  CaptureManifest manifest;
  std::vector<std::vector<ImageF>> frames;  ///< [camera][frame]
};

/// Reads manifest.json and every frame; checks that each file exists, has the camera's size (read
/// from its header, before the frame is decoded), decodes and has the declared bit depth. Throws
/// InputError naming the file and field.
[[nodiscard]] Capture load_capture(const std::filesystem::path& dir);
/// Reads only the manifest.
[[nodiscard]] CaptureManifest load_manifest(const std::filesystem::path& dir);

}  // namespace inspect3d
