#pragma once
// A capture rendered by the virtual scanner, held in memory as sl::reconstruct reads it: the
// manifest's rig, sequence and frames set by the caller, its cameras and frames filled here.
#include <vector>

#include "inspect3d/core/capture.hpp"
#include "inspect3d/core/image.hpp"
#include "inspect3d/sim/renderer.hpp"
#include "inspect3d/sim/scenes.hpp"

namespace inspect3d::test {

/// Renders `scene` on capture.manifest's rig under its frames: one manifest camera (without
/// files: the frames stay in memory) and one set of float frames per rig camera, in rig order.
/// Returns each camera's ground truth, in the same order.
inline std::vector<sim::GroundTruthImages> render_into(Capture& capture, const sim::Scene& scene,
                                                       const sim::RenderSettings& settings) {
  CaptureManifest& m = capture.manifest;
  const sim::RenderResult rr = sim::render_capture(scene, m.rig, m.frames, settings);
  std::vector<sim::GroundTruthImages> truth;
  for (const sim::CameraRender& cam : rr.cameras) {
    CameraFrames cf;
    cf.camera = cam.camera;
    cf.bit_depth = cam.bits;
    cf.files.resize(m.frames.size());
    m.cameras.push_back(cf);
    capture.frames.push_back(to_float_frames(cam.frames));
    truth.push_back(cam.ground_truth);
  }
  return truth;
}

}  // namespace inspect3d::test
