// The thermogram directory (docs/thermogram-format.md): thermogram.json + frames.
#include <algorithm>
#include <cmath>
#include <cstdio>

#include "inspect3d/core/atomic_file.hpp"
#include "inspect3d/core/error.hpp"
#include "inspect3d/core/image_io.hpp"
#include "inspect3d/core/json_util.hpp"
#include "inspect3d/thermo/thermogram_io.hpp"

namespace inspect3d::thermo {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

inline constexpr const char kFormatName[] = "inspect3d-thermogram";

/// PNG mapping value = offset + scale * DN. Integer values in 0..65535 are stored as they are
/// (exact); anything else spans the 16 bits linearly (error <= scale / 2).
struct DnMapping {
  double offset = 0.0;
  double scale = 1.0;
};

DnMapping choose_mapping(const std::vector<float>& v) {
  const auto [lo, hi] = std::minmax_element(v.begin(), v.end());
  const bool integral = std::all_of(v.begin(), v.end(), [](float x) { return x == std::round(x); });
  if (integral && *lo >= 0.0f && *hi <= 65535.0f) return {};
  const double span = static_cast<double>(*hi) - *lo;
  return {*lo, span > 0.0 ? span / 65535.0 : 1.0};
}

std::string frame_name(int k) {
  char name[32];
  std::snprintf(name, sizeof name, "frame_%05d.png", k);
  return name;
}

json frames_json_png(const fs::path& tmp, const Thermogram& t) {
  const DnMapping m = choose_mapping(t.values);
  json files = json::array();
  for (int k = 0; k < t.frames(); ++k) {
    ImageU16 img(t.width, t.height);
    const float* f = t.frame(k);
    for (size_t i = 0; i < img.pixels.size(); ++i)
      img.pixels[i] = static_cast<std::uint16_t>(
          std::clamp(std::lround((f[i] - m.offset) / m.scale), 0L, 65535L));
    write_png(tmp / frame_name(k), img);
    files.push_back(frame_name(k));
  }
  return {{"storage", "png16"}, {"files", files}, {"offset", m.offset}, {"scale", m.scale}};
}

json manifest_json(const Thermogram& t, const json& frames) {
  json j = {{"format", kFormatName},
            {"version", 1},
            {"width", t.width},
            {"height", t.height},
            {"unit", t.unit},
            {"pixel_mm", t.pixel_mm},
            {"times_s", t.times_s},
            {"excitation",
             {{"kind", to_string(t.excitation.kind)},
              {"start_s", t.excitation.start_s},
              {"duration_s", t.excitation.duration_s}}},
            {"frames", frames}};
  if (!t.camera.is_null()) j["camera"] = t.camera;
  return j;
}

/// A frame file named in the manifest: a plain name inside the directory (no '/', no '..').
fs::path frame_path(const fs::path& dir, const std::string& name, const std::string& where,
                    const std::string& field) {
  if (name.empty() || name.find('/') != std::string::npos || name == "." || name == "..")
    throw input_error(where, field, "'" + name + "' is not a file name inside the directory");
  return dir / name;
}

void read_png_frames(Thermogram& t, const json& fj, const fs::path& dir, const std::string& where) {
  const json& files = json_util::member(fj, "files", where, "frames");
  if (!files.is_array() || files.size() != t.times_s.size())
    throw input_error(where, "frames.files",
                      "expected an array of " + std::to_string(t.times_s.size()) +
                          " file names (one per times_s entry)");
  const double offset = json_util::finite_number(json_util::member(fj, "offset", where, "frames"),
                                                 where, "frames.offset");
  const double scale = json_util::finite_number(json_util::member(fj, "scale", where, "frames"),
                                                where, "frames.scale");
  t.values.resize(t.frame_pixels() * files.size());
  for (int k = 0; k < t.frames(); ++k) {
    const std::string field = "frames.files[" + std::to_string(k) + "]";
    const fs::path p = frame_path(dir, json_util::string(files[k], where, field), where, field);
    const GrayImageFile img = read_gray_image(p);
    if (img.file_bits != 16 || !img.values.same_size(t.width, t.height))
      throw input_error(p.string(), "image",
                        std::to_string(img.values.width) + " x " +
                            std::to_string(img.values.height) + " " +
                            std::to_string(img.file_bits) + "-bit, expected " +
                            std::to_string(t.width) + " x " + std::to_string(t.height) + " 16-bit");
    float* f = t.frame(k);
    for (size_t i = 0; i < img.values.pixels.size(); ++i)
      f[i] = static_cast<float>(offset + scale * img.values.pixels[i]);
  }
}

void read_npy_frames(Thermogram& t, const json& fj, const fs::path& dir, const std::string& where) {
  const std::string name =
      json_util::string(json_util::member(fj, "file", where, "frames"), where, "frames.file");
  const fs::path p = frame_path(dir, name, where, "frames.file");
  NpyArray a = read_npy(p);
  const std::vector<size_t> want = {t.times_s.size(), static_cast<size_t>(t.height),
                                    static_cast<size_t>(t.width)};
  if (a.shape != want)
    throw input_error(p.string(), "shape",
                      "expected (frames, height, width) = (" + std::to_string(want[0]) + ", " +
                          std::to_string(want[1]) + ", " + std::to_string(want[2]) + ")");
  t.values = std::move(a.data);
}

Excitation read_excitation(const json& j, const std::string& where) {
  const json& e = json_util::member(j, "excitation", where, "");
  Excitation x;
  x.kind = excitation_kind_from(json_util::string(json_util::member(e, "kind", where, "excitation"),
                                                  where, "excitation.kind"),
                                where, "excitation.kind");
  x.start_s = json_util::number_or(e, "start_s", 0.0, where, "excitation");
  x.duration_s = json_util::number_or(e, "duration_s", 0.0, where, "excitation");
  return x;
}

std::vector<double> read_times(const json& j, const std::string& where) {
  const json& tj = json_util::member(j, "times_s", where, "");
  if (!tj.is_array()) throw input_error(where, "times_s", "expected an array of numbers");
  if (tj.size() < 2 || tj.size() > static_cast<size_t>(kMaxThermogramFrames))
    throw input_error(where, "times_s",
                      std::to_string(tj.size()) + " frames (need 2 to " +
                          std::to_string(kMaxThermogramFrames) + ")");
  std::vector<double> times;
  for (size_t k = 0; k < tj.size(); ++k)
    times.push_back(json_util::finite_number(tj[k], where, "times_s[" + std::to_string(k) + "]"));
  return times;
}

}  // namespace

void write_thermogram(const fs::path& dir, const Thermogram& t,
                      const ThermogramWriteParams& params) {
  validate(t, t.source.empty() ? dir.string() : t.source);
  write_directory_atomically(dir, [&](const fs::path& tmp) {
    json frames;
    if (params.storage == FrameStorage::Npy) {
      write_npy(tmp / "frames.npy", t.values,
                {t.times_s.size(), static_cast<size_t>(t.height), static_cast<size_t>(t.width)});
      frames = {{"storage", "npy"}, {"file", "frames.npy"}};
    } else {
      frames = frames_json_png(tmp, t);
    }
    write_text_file(tmp / kManifestName, manifest_json(t, frames).dump(1) + "\n");
  });
}

Thermogram read_thermogram_dir(const fs::path& dir) {
  const fs::path mpath = dir / kManifestName;
  const std::string where = mpath.string();
  const json j = json_util::load_file(mpath);
  const std::string format =
      json_util::string(json_util::member(j, "format", where, ""), where, "format");
  if (format != kFormatName)
    throw input_error(where, "format", "'" + format + "', expected '" + kFormatName + "'");
  Thermogram t;
  t.source = dir.string();
  t.width = json_util::integer(json_util::member(j, "width", where, ""), where, "width");
  t.height = json_util::integer(json_util::member(j, "height", where, ""), where, "height");
  t.times_s = read_times(j, where);
  check_cube_size(t.width, t.height, t.frames(), where, "width/height/times_s");
  t.unit = json_util::string(json_util::member(j, "unit", where, ""), where, "unit");
  t.pixel_mm = json_util::number_or(j, "pixel_mm", 0.0, where, "");
  t.excitation = read_excitation(j, where);
  if (j.contains("camera")) t.camera = j["camera"];
  const json& fj = json_util::member(j, "frames", where, "");
  const std::string storage =
      json_util::string(json_util::member(fj, "storage", where, "frames"), where, "frames.storage");
  if (storage == "npy")
    read_npy_frames(t, fj, dir, where);
  else if (storage == "png16")
    read_png_frames(t, fj, dir, where);
  else
    throw input_error(where, "frames.storage", "'" + storage + "' is not npy or png16");
  validate(t, where);
  return t;
}

}  // namespace inspect3d::thermo
