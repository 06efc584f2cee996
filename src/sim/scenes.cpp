// Named scenes: registry, variants with defects, the bunny, and build_scene(name or file).
#include "inspect3d/sim/scenes.hpp"

#include <filesystem>

#include "inspect3d/core/data_dir.hpp"
#include "inspect3d/core/error.hpp"
#include "inspect3d/core/mesh_io.hpp"
#include "scene_file_json.hpp"
#include "scenes_params_json.hpp"

namespace inspect3d::sim {

namespace {
using detail::json;
namespace fs = std::filesystem;

// A named scene: a base builder, parameter values that differ from the base defaults, defects.
struct NamedScene {
  const char* name;
  const char* base;
  json params;
  std::vector<DefectSpec> defects;
};

std::vector<DefectSpec> end_cover_defects() {
  RaisedPatch paper;  // 0.1 mm paper, 5 x 3 mm, on the face between two bolt holes
  paper.at.centre = {12.6, 0.0, 0.0};
  paper.at.angle = 0.35;
  paper.thickness = 0.1;
  paper.outline = {{-2.5, -1.5}, {2.5, -1.5}, {2.5, 1.5}, {-2.5, 1.5}};
  Dent dent;  // opposite side of the face
  dent.at.centre = {-12.6, 0.0, 0.0};
  dent.radius = 1.5;
  dent.depth = 0.1;
  return {{"", paper}, {"", dent}};
}

std::vector<DefectSpec> coin_defects() {
  Scratch s;  // across the flat field between the star and the letters
  s.from = {-6.0, -4.5, 0.0};
  s.to = {6.0, -3.0, 0.0};
  s.width = 0.15;
  s.depth = 0.03;
  s.max_edge = 0.035;  // <= width / 4: about 4 edges across the groove
  return {{"", s}};
}

json bga_defect_params() {
  const BgaParams d;
  std::vector<double> h(static_cast<size_t>(d.rows) * d.cols, d.nominal_height);
  h[13] = 0.30;  // low (coplanarity failure)
  h[40] = 0.0;   // missing ball
  h[58] = 0.45;  // high
  return {{"bump_heights", h}};
}

const std::vector<NamedScene>& registry() {
  static const std::vector<NamedScene> r = {
      {"plane", "plane", json::object(), {}},
      {"sphere", "sphere", json::object(), {}},
      {"sphere_d150", "sphere", {{"radius", 75.0}, {"centre", {0.0, 0.0, -75.0}}}, {}},
      {"gauge_block", "gauge_block", json::object(), {}},
      {"bga", "bga", json::object(), {}},
      {"bga_defect", "bga", bga_defect_params(), {}},
      {"coin", "coin", json::object(), {}},
      {"coin_scratch", "coin", json::object(), coin_defects()},
      {"end_cover", "end_cover", json::object(), {}},
      {"end_cover_defect", "end_cover", json::object(), end_cover_defects()},
      {"bunny", "bunny", json::object(), {}},
  };
  return r;
}

Scene build_base(const std::string& base, const json& j, const fs::path& base_dir,
                 const std::string& where, const std::string& path) {
  if (base == "plane") return make_plane_scene(detail::plane_params(j, where, path));
  if (base == "sphere") return make_sphere_scene(detail::sphere_params(j, where, path));
  if (base == "gauge_block")
    return make_gauge_block_scene(detail::gauge_block_params(j, where, path));
  if (base == "bga") return make_bga_scene(detail::bga_params(j, where, path));
  if (base == "coin") return make_coin_scene(detail::coin_params(j, where, path));
  if (base == "end_cover") return make_end_cover_scene(detail::end_cover_params(j, where, path));
  return make_bunny_scene(detail::bunny_params(j, where, path), base_dir);
}

const NamedScene* find_entry(const std::string& name) {
  for (const auto& e : registry())
    if (name == e.name) return &e;
  return nullptr;
}

std::string known_names() {
  std::string s;
  for (const auto& n : scene_names()) s += (s.empty() ? "" : ", ") + n;
  return s;
}
}  // namespace

namespace detail {
void check_named_scene_params(const std::string& name, const json& params, const std::string& where,
                              const std::string& path) {
  const NamedScene* entry = find_entry(name);
  if (!entry)
    throw InputError(where + ": unknown scene '" + name + "' (known: " + known_names() + ")");
  if (!params.is_null() && !params.is_object())
    throw input_error(where, path, "expected an object, got " + params.dump());
  json merged = entry->params;
  if (params.is_object()) merged.merge_patch(params);
  const std::string base = entry->base;
  if (base == "plane") (void)plane_params(merged, where, path);
  if (base == "sphere") (void)sphere_params(merged, where, path);
  if (base == "gauge_block") (void)gauge_block_params(merged, where, path);
  if (base == "bga") (void)bga_params(merged, where, path);
  if (base == "coin") (void)coin_params(merged, where, path);
  if (base == "end_cover") (void)end_cover_params(merged, where, path);
  if (base == "bunny") (void)bunny_params(merged, where, path);
}
}  // namespace detail

std::vector<std::string> scene_names() {
  std::vector<std::string> names;
  for (const auto& e : registry()) names.emplace_back(e.name);
  return names;
}

Scene build_named_scene(const std::string& name, const json& params, const fs::path& base_dir,
                        const std::string& where, const std::string& path) {
  const NamedScene* entry = find_entry(name);
  if (!entry)
    throw InputError(where + ": unknown scene '" + name + "' (known: " + known_names() + ")");
  if (!params.is_null() && !params.is_object())
    throw input_error(where, path, "expected an object, got " + params.dump());
  json merged = entry->params;
  if (params.is_object()) merged.merge_patch(params);
  Scene s;
  try {
    s = build_base(entry->base, merged, base_dir, where, path);
  } catch (const InputError& e) {
    const std::string msg = e.what();
    if (msg.rfind(where, 0) == 0) throw;  // already names the source
    throw InputError(where + ": " + path + ": " + msg);
  }
  s.name = name;
  apply_defects(s, entry->defects);
  return s;
}

Scene make_bunny_scene(const BunnyParams& p, const fs::path& base_dir) {
  fs::path file(p.path);
  if (file.empty()) file = data_file("meshes/stanford-bunny.obj", "bunny.path");
  if (file.is_relative() && !base_dir.empty()) file = base_dir / file;
  if (!fs::is_regular_file(file))
    throw InputError("bunny.path: mesh file '" + file.string() + "' not found (working directory " +
                     fs::current_path().string() + "; set the scene's \"path\" parameter)");
  TriangleMesh mesh = read_mesh(file);
  if (mesh.empty()) throw InputError("bunny.path: '" + file.string() + "' has no triangles");
  if (p.y_up) {
    Eigen::Isometry3d up = Eigen::Isometry3d::Identity();
    up.linear() << 1, 0, 0, 0, 0, -1, 0, 1, 0;  // +y -> +z, +z -> -y
    mesh.transform(up);
  }
  Eigen::AlignedBox3d box;  // referenced vertices only: the bunny has 1,113 unused ones
  for (const auto& t : mesh.triangles)
    for (int k = 0; k < 3; ++k) box.extend(mesh.vertices[t[k]].cast<double>());
  const double scale = p.size / box.sizes().maxCoeff();
  const Eigen::Vector3d centre = box.center();
  for (auto& v : mesh.vertices) v = (scale * (v.cast<double>() - centre)).cast<float>();
  Scene s;
  s.name = "bunny";
  s.meshes.push_back({"bunny", std::move(mesh), p.material});
  const Eigen::Vector3d lo = scale * (box.min() - centre), hi = scale * (box.max() - centre);
  s.truth_json = json{{"path", file.string()},
                      {"scale", scale},
                      {"bounds_min", detail::to_json(lo)},
                      {"bounds_max", detail::to_json(hi)}}
                     .dump();
  return s;
}

Scene build_scene(const std::string& name_or_json_path) {
  const fs::path p(name_or_json_path);
  if (p.extension() == ".json") return build_scene(load_scene_file(p));
  if (find_entry(name_or_json_path)) return build_named_scene(name_or_json_path);
  if (fs::is_regular_file(p)) return build_scene(load_scene_file(p));
  throw InputError("scene: unknown scene '" + name_or_json_path + "' (known: " + known_names() +
                   "; or a path to a .json scene file)");
}

}  // namespace inspect3d::sim
