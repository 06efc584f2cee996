// The library directory: library.json + model.ply (+ reference_mesh.ply) + per keyframe a PNG
// and two feature files (docs/library-format.md).
#include <cstdio>
#include <set>

#include "inspect3d/core/atomic_file.hpp"
#include "inspect3d/core/error.hpp"
#include "inspect3d/core/image_io.hpp"
#include "inspect3d/core/json_util.hpp"
#include "inspect3d/core/limits.hpp"
#include "inspect3d/core/mesh_io.hpp"
#include "inspect3d/core/ply.hpp"
#include "inspect3d/register/library.hpp"
#include "library_internal.hpp"

namespace inspect3d::reg {
namespace {

namespace fs = std::filesystem;
namespace ju = json_util;
using nlohmann::json;

constexpr const char kFormat[] = "inspect3d-library";
constexpr int kVersion = 1;

using library_detail::keyframe_stem;

json camera_to_json(const PosedDevice& c) {
  return {{"width", c.model.width},
          {"height", c.model.height},
          {"K", ju::to_json(c.model.K)},
          {"distortion", c.model.distortion},
          {"camera_from_keyframe", ju::to_json(c.dev_from_world)}};
}

json keyframe_json(const LibraryKeyframe& kf, const std::string& stem) {
  return {
      {"id", kf.id},
      {"keyframe_from_model", ju::to_json(kf.keyframe_from_model)},
      {"camera", kf.camera ? camera_to_json(*kf.camera) : json(nullptr)},
      {"image", {{"file", stem + ".png"}, {"width", kf.image.width}, {"height", kf.image.height}}},
      {"orb", {{"file", stem + "_orb.feat"}, {"count", kf.orb.size()}}},
      {"sift", {{"file", stem + "_sift.feat"}, {"count", kf.sift.size()}}}};
}

json library_json(const StandardLibrary& lib) {
  json kfs = json::array();
  for (size_t i = 0; i < lib.keyframes.size(); ++i)
    kfs.push_back(keyframe_json(lib.keyframes[i], keyframe_stem(i)));
  json j = {{"format", kFormat},
            {"version", kVersion},
            {"units", "mm"},
            {"convention",
             "p_keyframe = keyframe_from_model * p_model; p_camera = camera_from_keyframe * "
             "p_keyframe (mm, 4x4 row-major); pixel (0,0) = centre of the top-left pixel"},
            {"model",
             {{"file", "model.ply"},
              {"points", lib.model.size()},
              {"origin_mm", ju::to_json(lib.model.origin)}}},
            {"reference_mesh", nullptr},
            {"keyframes", kfs},
            {"info", lib.info}};
  if (lib.reference_mesh)
    j["reference_mesh"] = {{"file", "reference_mesh.ply"},
                           {"triangles", lib.reference_mesh->triangles.size()}};
  return j;
}

// A file named in library.json: a plain name inside the directory, never a path out of it.
fs::path member_file(const fs::path& dir, const json& j, const std::string& where,
                     const std::string& path) {
  const std::string name = ju::string(ju::member(j, "file", where, path), where, path + ".file");
  if (name.empty() || fs::path(name).filename() != fs::path(name) || name == "." || name == "..")
    throw input_error(where, path + ".file", "'" + name + "' is not a plain file name");
  const fs::path p = dir / name;
  if (!fs::is_regular_file(p))
    throw input_error(where, path + ".file", "'" + name + "' is missing from the library");
  return p;
}

size_t count_field(const json& j, const std::string& where, const std::string& path) {
  const int n = ju::integer(ju::member(j, "count", where, path), where, path + ".count");
  if (n < 0) throw input_error(where, path + ".count", std::to_string(n) + " < 0");
  return static_cast<size_t>(n);
}

std::optional<PosedDevice> camera_from_json(const json& j, const std::string& where,
                                            const std::string& path) {
  if (j.is_null()) return std::nullopt;
  if (!j.is_object()) throw input_error(where, path, "expected an object or null");
  PosedDevice c;
  c.model.width = ju::integer(ju::member(j, "width", where, path), where, path + ".width");
  c.model.height = ju::integer(ju::member(j, "height", where, path), where, path + ".height");
  limits::check_image_size(c.model.width, c.model.height, where, path + ".width/height");
  c.model.K = ju::matrix3(ju::member(j, "K", where, path), where, path + ".K");
  const Eigen::Matrix3d& K = c.model.K;
  if (!(K(0, 0) > 0 && K(1, 1) > 0) || K(1, 0) != 0 || K(2, 0) != 0 || K(2, 1) != 0 || K(2, 2) != 1)
    throw input_error(where, path + ".K", "not a camera matrix (fx, fy > 0, last row 0 0 1)");
  const json& d = ju::member(j, "distortion", where, path);
  if (!d.is_array() || d.size() != 5)
    throw input_error(where, path + ".distortion", "expected [k1, k2, p1, p2, k3]");
  for (size_t i = 0; i < 5; ++i)
    c.model.distortion[i] =
        ju::finite_number(d[i], where, path + ".distortion[" + std::to_string(i) + "]");
  c.dev_from_world = ju::rigid_transform(ju::member(j, "camera_from_keyframe", where, path), where,
                                         path + ".camera_from_keyframe");
  return c;
}

ImageU8 read_keyframe_image(const fs::path& dir, const json& j, const std::string& where,
                            const std::string& path) {
  const fs::path file = member_file(dir, j, where, path);
  const GrayImageFile img = read_gray_image(file);
  if (img.file_bits != 8) throw input_error(file.string(), "bit depth", "expected an 8-bit PNG");
  const int w = ju::integer(ju::member(j, "width", where, path), where, path + ".width");
  const int h = ju::integer(ju::member(j, "height", where, path), where, path + ".height");
  if (!img.values.same_size(w, h))
    throw input_error(where, path + ".width/height",
                      std::to_string(w) + "x" + std::to_string(h) + " but " + file.string() +
                          " is " + std::to_string(img.values.width) + "x" +
                          std::to_string(img.values.height));
  ImageU8 out(w, h);
  for (size_t i = 0; i < out.pixels.size(); ++i)
    out.pixels[i] = static_cast<std::uint8_t>(img.values.pixels[i]);
  return out;
}

ViewFeatures read_keyframe_features(const fs::path& dir, const json& j, FeatureType type,
                                    const ImageU8& image, const std::string& where,
                                    const std::string& path) {
  if (!j.is_object()) throw input_error(where, path, "expected an object {file, count}");
  const fs::path file = member_file(dir, j, where, path);
  ViewFeatures f = library_detail::read_features(file, type);
  if (f.size() != count_field(j, where, path))
    throw input_error(where, path + ".count",
                      "says " + std::to_string(count_field(j, where, path)) + " but " +
                          file.string() + " holds " + std::to_string(f.size()));
  for (size_t i = 0; i < f.size(); ++i) {
    const Eigen::Vector2d& uv = f.uv[i];
    if (uv.x() < -0.5 || uv.y() < -0.5 || uv.x() > image.width - 0.5 || uv.y() > image.height - 0.5)
      throw input_error(file.string(), "uv[" + std::to_string(i) + "]", "outside the image");
  }
  return f;
}

LibraryKeyframe read_keyframe(const fs::path& dir, const json& j, const std::string& where,
                              const std::string& path) {
  if (!j.is_object()) throw input_error(where, path, "expected an object");
  LibraryKeyframe kf;
  kf.id = ju::integer(ju::member(j, "id", where, path), where, path + ".id");
  kf.keyframe_from_model = ju::rigid_transform(ju::member(j, "keyframe_from_model", where, path),
                                               where, path + ".keyframe_from_model");
  kf.camera = camera_from_json(ju::member(j, "camera", where, path), where, path + ".camera");
  const json& image = ju::member(j, "image", where, path);
  if (!image.is_object()) throw input_error(where, path + ".image", "expected an object");
  kf.image = read_keyframe_image(dir, image, where, path + ".image");
  kf.image_file = image["file"].get<std::string>();
  kf.orb = read_keyframe_features(dir, ju::member(j, "orb", where, path), FeatureType::Orb,
                                  kf.image, where, path + ".orb");
  kf.sift = read_keyframe_features(dir, ju::member(j, "sift", where, path), FeatureType::Sift,
                                   kf.image, where, path + ".sift");
  return kf;
}

PointCloud read_model(const fs::path& dir, const json& j, const std::string& where) {
  if (!j.is_object()) throw input_error(where, "model", "expected an object");
  PointCloud model = read_ply(member_file(dir, j, where, "model")).cloud;
  const int points = ju::integer(ju::member(j, "points", where, "model"), where, "model.points");
  if (points < 0 || static_cast<size_t>(points) != model.size())
    throw input_error(
        where, "model.points",
        std::to_string(points) + " but the PLY holds " + std::to_string(model.size()));
  model.origin = ju::vector3(ju::member(j, "origin_mm", where, "model"), where, "model.origin_mm");
  return model;
}

}  // namespace

void write_library(const fs::path& dir, const StandardLibrary& lib) {
  write_directory_atomically(dir, [&](const fs::path& tmp) {
    if (lib.model.origin.isZero(0.0)) {
      write_ply(tmp / "model.ply", lib.model);
    } else {  // the origin goes to library.json; the PLY keeps the exact float offsets
      PointCloud offsets = lib.model;
      offsets.origin.setZero();
      write_ply(tmp / "model.ply", offsets);
    }
    if (lib.reference_mesh) write_ply(tmp / "reference_mesh.ply", *lib.reference_mesh);
    for (size_t i = 0; i < lib.keyframes.size(); ++i) {
      const LibraryKeyframe& kf = lib.keyframes[i];
      const std::string stem = keyframe_stem(i);
      write_png(tmp / (stem + ".png"), kf.image);
      library_detail::write_features(tmp / (stem + "_orb.feat"), kf.orb);
      library_detail::write_features(tmp / (stem + "_sift.feat"), kf.sift);
    }
    write_text_file(tmp / "library.json", library_json(lib).dump(2) + "\n");
  });
}

StandardLibrary read_library(const fs::path& dir) {
  const fs::path json_path = dir / "library.json";
  const std::string where = json_path.string();
  if (!fs::is_regular_file(json_path))
    throw input_error(where, "(file)", "missing: " + dir.string() + " is not a library directory");
  const json j = ju::load_file(json_path);
  if (!j.is_object()) throw input_error(where, "(top level)", "expected an object");
  if (ju::string(ju::member(j, "format", where, ""), where, "format") != kFormat)
    throw input_error(where, "format", std::string("expected '") + kFormat + "'");
  const int version = ju::integer(ju::member(j, "version", where, ""), where, "version");
  if (version != kVersion)
    throw input_error(where, "version", std::to_string(version) + " (this reader knows 1)");
  StandardLibrary lib;
  lib.model = read_model(dir, ju::member(j, "model", where, ""), where);
  if (auto it = j.find("reference_mesh"); it != j.end() && !it->is_null())
    lib.reference_mesh = read_mesh(member_file(dir, *it, where, "reference_mesh"));
  const json& kfs = ju::member(j, "keyframes", where, "");
  if (!kfs.is_array() || kfs.empty())
    throw input_error(where, "keyframes", "expected a non-empty array");
  std::set<int> ids;
  for (size_t i = 0; i < kfs.size(); ++i) {
    const std::string path = "keyframes[" + std::to_string(i) + "]";
    lib.keyframes.push_back(read_keyframe(dir, kfs[i], where, path));
    if (!ids.insert(lib.keyframes.back().id).second)
      throw input_error(where, path + ".id", std::to_string(lib.keyframes.back().id) + " repeats");
  }
  if (auto it = j.find("info"); it != j.end()) {
    if (!it->is_object()) throw input_error(where, "info", "expected an object");
    lib.info = *it;
  }
  return lib;
}

size_t library_disk_bytes(const fs::path& dir) {
  size_t bytes = 0;
  std::error_code ec;
  for (const auto& e : fs::directory_iterator(dir, ec))
    if (e.is_regular_file(ec)) bytes += e.file_size(ec);
  if (ec) throw input_error(dir.string(), "(directory)", ec.message());
  return bytes;
}

}  // namespace inspect3d::reg
