#include "inspect3d/core/capture.hpp"

#include <algorithm>

#include "inspect3d/core/error.hpp"
#include "inspect3d/core/image_io.hpp"
#include "inspect3d/core/json_util.hpp"

namespace inspect3d {

using nlohmann::json;
namespace ju = json_util;
namespace fs = std::filesystem;

namespace {

json ground_truth_to_json(const CameraGroundTruth& g) {
  json j = json::object();
  if (!g.depth.empty()) j["depth"] = g.depth;
  if (!g.xyz.empty()) j["xyz"] = g.xyz;
  if (!g.proj_uv.empty()) j["proj_uv"] = g.proj_uv;
  if (!g.mask.empty()) j["mask"] = g.mask;
  return j;
}

CameraGroundTruth ground_truth_from_json(const json& j, const std::string& where,
                                         const std::string& path) {
  CameraGroundTruth g;
  g.depth = ju::string_or(j, "depth", "", where, path);
  g.xyz = ju::string_or(j, "xyz", "", where, path);
  g.proj_uv = ju::string_or(j, "proj_uv", "", where, path);
  g.mask = ju::string_or(j, "mask", "", where, path);
  return g;
}

// Index in `stated` of each frame make_frames() generates; the stated list must be a permutation
// of the generated one, so real captures may keep their own projection order.
std::vector<int> canonical_order(const std::vector<FrameSpec>& generated,
                                 const std::vector<FrameSpec>& stated, const std::string& where) {
  if (stated.size() != generated.size())
    throw input_error(where, "frames",
                      "the sequence has " + std::to_string(generated.size()) +
                          " frames but the manifest lists " + std::to_string(stated.size()));
  std::vector<int> order(generated.size(), -1);
  std::vector<bool> used(stated.size(), false);
  for (size_t g = 0; g < generated.size(); ++g) {
    for (size_t s = 0; s < stated.size(); ++s) {
      if (!used[s] && same_formula(generated[g], stated[s])) {
        order[g] = static_cast<int>(s);
        used[s] = true;
        break;
      }
    }
    if (order[g] < 0) {
      // Name the manifest entry that is left over: that is the one to fix.
      const size_t s =
          static_cast<size_t>(std::find(used.begin(), used.end(), false) - used.begin());
      throw input_error(where, "frames[" + std::to_string(s) + "]",
                        frame_to_json(stated[s]).dump() +
                            " is no frame of the sequence, which expects " +
                            frame_to_json(generated[g]).dump() + " (\"" + generated[g].role +
                            "\") and has no other frame left: frames from a different sequence?");
    }
  }
  return order;
}

}  // namespace

json manifest_to_json(const CaptureManifest& m) {
  json j;
  j["format"] = "inspect3d-capture";
  j["version"] = 1;
  j["rig"] = rig_to_json(m.rig);
  j["sequence"] = sequence_to_json(m.sequence);
  j["frames"] = json::array();
  for (const auto& f : m.frames) j["frames"].push_back(frame_to_json(f));
  j["cameras"] = json::array();
  for (const auto& c : m.cameras) {
    json cj = {{"name", c.camera}, {"bit_depth", c.bit_depth}, {"files", c.files}};
    const json gt = ground_truth_to_json(c.ground_truth);
    if (!gt.empty()) cj["ground_truth"] = gt;
    j["cameras"].push_back(cj);
  }
  if (!m.scene_mesh.empty()) j["ground_truth"] = {{"scene_mesh", m.scene_mesh}};
  if (!m.extra.is_null()) j["info"] = m.extra;
  return j;
}

CaptureManifest manifest_from_json(const json& j, const std::string& where) {
  if (!j.is_object()) throw input_error(where, "", "expected a JSON object");
  if (ju::string_or(j, "format", "", where, "") != "inspect3d-capture")
    throw input_error(where, "format", "expected \"inspect3d-capture\"");
  const int version = ju::integer(ju::member(j, "version", where, ""), where, "version");
  if (version != 1)
    throw input_error(where, "version", "unsupported version " + std::to_string(version));
  CaptureManifest m;
  m.rig = rig_from_json(ju::member(j, "rig", where, ""), where + ": rig");
  m.sequence = sequence_from_json(ju::member(j, "sequence", where, ""), where);
  const json& frames = ju::member(j, "frames", where, "");
  if (!frames.is_array()) throw input_error(where, "frames", "expected an array");
  for (size_t i = 0; i < frames.size(); ++i)
    m.frames.push_back(frame_from_json(frames[i], where + ": frames[" + std::to_string(i) + "]"));
  std::vector<FrameSpec> generated;
  try {
    generated = make_frames(m.sequence);
  } catch (const InputError& e) {
    throw input_error(where, "", e.what());
  }
  canonical_order(generated, m.frames, where);  // validates
  const json& cams = ju::member(j, "cameras", where, "");
  if (!cams.is_array() || cams.size() != m.rig.cameras.size())
    throw input_error(
        where, "cameras",
        "need one entry per rig camera (" + std::to_string(m.rig.cameras.size()) + ")");
  for (size_t i = 0; i < cams.size(); ++i) {
    const std::string p = "cameras[" + std::to_string(i) + "]";
    CameraFrames c;
    c.camera = ju::string(ju::member(cams[i], "name", where, p), where, p + ".name");
    if (c.camera != m.rig.cameras[i].name)
      throw input_error(where, p + ".name",
                        "\"" + c.camera + "\" is not rig camera " + std::to_string(i) + " (\"" +
                            m.rig.cameras[i].name + "\")");
    c.bit_depth = ju::integer_or(cams[i], "bit_depth", 8, where, p);
    if (c.bit_depth != 8 && c.bit_depth != 10 && c.bit_depth != 12 && c.bit_depth != 16)
      throw input_error(where, p + ".bit_depth", "must be 8, 10, 12 or 16");
    const json& files = ju::member(cams[i], "files", where, p);
    if (!files.is_array()) throw input_error(where, p + ".files", "expected an array of paths");
    for (size_t k = 0; k < files.size(); ++k)
      c.files.push_back(ju::string(files[k], where, p + ".files[" + std::to_string(k) + "]"));
    if (c.files.size() != m.frames.size())
      throw input_error(where, p + ".files",
                        "lists " + std::to_string(c.files.size()) + " files for " +
                            std::to_string(m.frames.size()) + " frames");
    if (auto it = cams[i].find("ground_truth"); it != cams[i].end())
      c.ground_truth = ground_truth_from_json(*it, where, p + ".ground_truth");
    m.cameras.push_back(c);
  }
  if (auto it = j.find("ground_truth"); it != j.end())
    m.scene_mesh = ju::string_or(*it, "scene_mesh", "", where, "ground_truth");
  if (auto it = j.find("info"); it != j.end()) m.extra = *it;
  return m;
}

CaptureManifest load_manifest(const fs::path& dir) {
  const fs::path file = dir / "manifest.json";
  if (!fs::is_directory(dir))
    throw input_error(dir.string(), "", "capture directory does not exist");
  return manifest_from_json(ju::load_file(file), file.string());
}

Capture load_capture(const fs::path& dir) {
  Capture cap;
  cap.dir = dir;
  cap.manifest = load_manifest(dir);
  const auto& m = cap.manifest;
  const std::vector<int> order =
      canonical_order(make_frames(m.sequence), m.frames, (dir / "manifest.json").string());
  cap.frames.resize(m.cameras.size());
  for (size_t c = 0; c < m.cameras.size(); ++c) {
    const auto& cam = m.cameras[c];
    const auto& model = m.rig.cameras[c].device.model;
    const float max_dn = static_cast<float>((1 << cam.bit_depth) - 1);
    cap.frames[c].resize(order.size());
    for (size_t g = 0; g < order.size(); ++g) {
      const fs::path file = dir / cam.files[order[g]];
      // The size from the file's header, so a wrong-sized frame is never decoded.
      const ImageHeader header = read_image_header(file);
      if (header.width != model.width || header.height != model.height)
        throw input_error(file.string(), "",
                          "frame is " + std::to_string(header.width) + "x" +
                              std::to_string(header.height) + " but camera \"" + cam.camera +
                              "\" is " + std::to_string(model.width) + "x" +
                              std::to_string(model.height));
      GrayImageFile img = read_gray_image(file);
      const int expected_file_bits = cam.bit_depth == 8 ? 8 : 16;
      if (img.file_bits != expected_file_bits)
        throw input_error(file.string(), "",
                          std::to_string(img.file_bits) +
                              "-bit file, but the manifest declares bit_depth " +
                              std::to_string(cam.bit_depth));
      const float peak = *std::max_element(img.values.pixels.begin(), img.values.pixels.end());
      if (peak > max_dn)
        throw input_error(file.string(), "",
                          "value " + std::to_string(static_cast<int>(peak)) +
                              " exceeds bit_depth " + std::to_string(cam.bit_depth));
      cap.frames[c][g] = std::move(img.values);
    }
  }
  return cap;
}

}  // namespace inspect3d
