// write_capture: renders a sequence and writes the capture directory of docs/capture-format.md
// section 4, atomically.
#include "inspect3d/sim/capture_writer.hpp"

#include <cstdio>
#include <nlohmann/json.hpp>

#include "inspect3d/core/atomic_file.hpp"
#include "inspect3d/core/capture.hpp"
#include "inspect3d/core/error.hpp"
#include "inspect3d/core/image_io.hpp"
#include "inspect3d/core/ply.hpp"
#include "inspect3d/sim/renderer.hpp"

namespace inspect3d::sim {

namespace fs = std::filesystem;
using nlohmann::json;

namespace {

// Camera names become folder and file names; anything but [A-Za-z0-9_-] falls back to cam<i>.
std::string file_stem(const std::string& name, size_t index) {
  bool safe = !name.empty();
  for (char c : name)
    safe = safe && ((c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') ||
                    c == '_' || c == '-');
  return safe ? name : "cam" + std::to_string(index);
}

std::vector<float> to_float(const BulkVector<double>& v) {
  return std::vector<float>(v.begin(), v.end());
}

void write_frame_png(const fs::path& path, const ImageU16& dn, int bits) {
  if (bits != 8) return write_png(path, dn);
  ImageU8 img(dn.width, dn.height);
  for (size_t i = 0; i < dn.size(); ++i) img.pixels[i] = static_cast<std::uint8_t>(dn.pixels[i]);
  write_png(path, img);
}

CameraGroundTruth write_ground_truth(const fs::path& dir, const std::string& stem,
                                     const GroundTruthImages& gt) {
  const size_t h = gt.height, w = gt.width;
  CameraGroundTruth files{"gt/" + stem + "_depth.npy", "gt/" + stem + "_xyz.npy",
                          "gt/" + stem + "_proj_uv.npy", "gt/" + stem + "_mask.png"};
  write_npy(dir / files.depth, to_float(gt.depth), {h, w});
  write_npy(dir / files.xyz, to_float(gt.xyz), {h, w, 3});
  write_npy(dir / files.proj_uv, to_float(gt.proj_uv), {h, w, 2});
  write_png(dir / files.mask, gt.mask);
  return files;
}

json capture_info(const Scene& scene, const RenderSettings& settings, const RenderResult& r) {
  json truth = json::parse(scene.truth_json, nullptr, false);
  if (truth.is_discarded()) truth = scene.truth_json;  // keep malformed text rather than lose it
  return {{"simulator",
           {{"renderer", "inspect3d virtual scanner (include/inspect3d/sim/renderer.hpp)"},
            {"settings", render_settings_to_json(settings)},
            {"camera_rays", r.camera_rays},
            {"shadow_rays", r.shadow_rays}}},
          {"scene", {{"name", scene.name}, {"truth", truth}}}};
}

}  // namespace

void write_capture(const fs::path& dir, const Scene& scene, const Rig& rig,
                   const SequenceSpec& sequence, const RenderSettings& settings) {
  write_capture(dir, scene, rig, sequence, settings, FrameProgress{});
}

void write_capture(const fs::path& dir, const Scene& scene, const Rig& rig,
                   const SequenceSpec& sequence, const RenderSettings& settings,
                   const FrameProgress& progress) {
  const PinholeModel& pm = rig.projector.device.model;
  if (sequence.projector_width != pm.width || sequence.projector_height != pm.height)
    throw input_error("sequence", "projector_width/height",
                      std::to_string(sequence.projector_width) + "x" +
                          std::to_string(sequence.projector_height) +
                          " differs from the rig projector's " + std::to_string(pm.width) + "x" +
                          std::to_string(pm.height));
  const std::vector<FrameSpec> frames = make_frames(sequence);
  const CaptureRenderer renderer(scene, rig, settings);
  RenderResult result = renderer.start_result();
  CaptureManifest m;
  m.rig = rig;
  m.sequence = sequence;
  m.frames = frames;
  m.scene_mesh = "gt/scene.ply";
  m.extra = capture_info(scene, settings, result);
  write_directory_atomically(dir, [&](const fs::path& tmp) {
    fs::create_directories(tmp / "gt");
    for (size_t c = 0; c < rig.cameras.size(); ++c) {
      const std::string stem = file_stem(rig.cameras[c].name, c);
      fs::create_directories(tmp / stem);
      CameraFrames cf{rig.cameras[c].name, rig.cameras[c].sensor.bits, {}, {}};
      cf.ground_truth = write_ground_truth(tmp, stem, result.cameras[c].ground_truth);
      m.cameras.push_back(cf);
    }
    for (size_t f = 0; f < frames.size(); ++f) {
      renderer.render_frame(static_cast<int>(f), frames[f], result);
      for (size_t c = 0; c < rig.cameras.size(); ++c) {
        char name[32];
        std::snprintf(name, sizeof name, "/frame_%03zu.png", f);
        const std::string rel = file_stem(rig.cameras[c].name, c) + name;
        write_frame_png(tmp / rel, result.cameras[c].frames.back(), result.cameras[c].bits);
        m.cameras[c].files.push_back(rel);
        result.cameras[c].frames.clear();  // stream: one frame in memory at a time
        result.cameras[c].radiance.clear();
      }
      if (progress) progress(static_cast<int>(f + 1), static_cast<int>(frames.size()));
    }
    write_ply(tmp / m.scene_mesh, scene.merged_mesh());
    write_text_file(tmp / "manifest.json", manifest_to_json(m).dump(2) + "\n");
  });
}

}  // namespace inspect3d::sim
