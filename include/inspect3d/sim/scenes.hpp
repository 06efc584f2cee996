#pragma once
// Procedural, parameterized scenes for the virtual scanner, and the JSON scene file.
//
// World frame of every built-in part: centred on the z axis, its main top face at z = 0 facing
// +z (the default rig, core default_rig(), looks down at the origin from ~150 mm along +z and sees
// ~52 x 39 mm there), units mm. Scene::truth_json holds the facts tests compare against; every
// builder documents its keys; defects add "defects" (defects.hpp).
//
// Named scenes (build_scene(name), scene_names()):
//   plane            48 x 36 mm matte plane patch                     PlaneParams
//   sphere           analytic sphere r = 15 mm at the origin          SphereParams
//   sphere_d150      Ø150 mm sphere, apex at the origin (r = 75, centre z = -75)
//   gauge_block      base plate + 3 steel blocks 1, 2, 4 mm high     GaugeBlockParams
//   bga              green board + 9 x 8 = 72 solder bumps            BgaParams
//   bga_defect       bga with bump 13 low (0.30), 40 missing, 58 high (0.45)
//   coin             polished Ø25 disc with 0.15 mm relief           CoinParams
//   coin_scratch     coin with a 0.15 mm wide, 0.03 mm deep scratch in the field
//   end_cover        painted Ø36 cover: boss, bore, 4 bolt holes      EndCoverParams
//   end_cover_defect end cover + 0.1 mm pasted paper patch + 0.1 mm dent (the demo scene)
//   bunny            Stanford bunny ($INSPECT3D_DATA), ~40 mm, centred  BunnyParams
//
// ---- Scene file (JSON) ----------------------------------------------------------------------
// build_scene(arg) reads a file when arg ends in ".json", or is no scene name but an existing file:
//   {
//     "name": "my_part",                        optional, default: the file stem
//     "objects": [ object, ... ],               required, at least one
//     "defects": [ defect, ... ]                optional, applied in order after all objects
//   }
// object: {"type": T, "name": "...", "pose": {"R": [[3x3 rows]], "t": [x, y, z]}, ...fields}
//   "name" optional (default "<type><index>"); mesh objects are named "<name>/<piece>" for
//   nested scenes. "pose" optional (identity): maps the object's own frame to the world, R must
//   be a rotation. Fields by type (all optional unless marked, defaults in the structs below):
//   "plane":    centre [3], normal [3], size [2], cells, material
//   "sphere":   centre [3], radius, material                (pose moves the centre)
//   "box":      size [3], chamfer, material                 (centred on its origin)
//   "cylinder": radius, height, segments, chamfer_top, chamfer_bottom, material (z 0..height)
//   "mesh":     path (required; relative to the scene file's folder), scale, centre (bool:
//               move the bounding-box centre to the origin before scale and pose), material
//   "scene":    scene (required, a name above), params {fields of its Params struct, e.g.
//               {"bump_heights": [...]} for bga; paths relative to the scene file's folder}
// material: a name ("matte_plaster", "painted_metal", "polished_metal", "dark_plastic",
//   "pcb_green") or {"name", "albedo" [0,1], "specular" [0,1], "roughness" (0,1]}.
// defect: {"type": "raised_patch" | "dent" | "scratch" | "missing_material", "object": name
//   (optional: only meshes of that object), fields of the struct in defects.hpp:
//   raised_patch: centre, normal, angle (rad), slab, thickness, outline [[u,v],...] or
//                 ellipse_semi_axes [a,b], max_edge
//   dent:         centre, normal, angle, slab, depth, radius, max_edge
//   scratch:      from, to, normal, width, depth, slab, max_edge
//   missing_material: centre, radius, direction (into the material), max_edge}
// Vectors are JSON arrays of numbers, lengths in mm, angles in rad. Unknown fields, wrong types
// and out-of-range values throw InputError "<file>: <field path>: <what>".
// truth_json of a file scene: {"name", "objects": [{"name", "type", "pose", "truth": the
//   object's own truth in its own frame}], "defects": [...] (world frame)}.
// Example:
//   {"name": "plate_with_paper",
//    "objects": [{"type": "box", "size": [40, 30, 4], "pose": {"t": [0, 0, -2]},
//                 "material": "painted_metal"}],
//    "defects": [{"type": "raised_patch", "centre": [0, 0, 0], "thickness": 0.1,
//                 "outline": [[-3, -2], [3, -2], [3, 2], [-3, 2]]}]}
#include <Eigen/Core>
#include <Eigen/Geometry>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>
#include <variant>
#include <vector>

#include "inspect3d/sim/defects.hpp"
#include "inspect3d/sim/primitives.hpp"
#include "inspect3d/sim/scene.hpp"

namespace inspect3d::sim {

/// Plane patch. truth: {"plane": {"centre", "normal", "size_mm"}}.
struct PlaneParams {
  Eigen::Vector3d centre = Eigen::Vector3d::Zero();
  Eigen::Vector3d normal = Eigen::Vector3d::UnitZ();
  Eigen::Vector2d size{48.0, 36.0};  ///< mm along plane_axes(normal) u, v: inside the ~52x39 field
  int cells = 1;                     ///< quads per side (defects refine locally anyway)
  Material material = material_by_name("matte_plaster");
};

/// Analytic sphere. truth: {"sphere": {"centre", "radius_mm"}}.
struct SphereParams {
  Eigen::Vector3d centre = Eigen::Vector3d::Zero();
  double radius = 15.0;  ///< mm: Ø30 fits the 39 mm field height
  Material material = material_by_name("matte_plaster");
};

/// Base plate (top face z = 0) with blocks of known heights in a row along x.
/// truth: {"reference_z_mm": 0, "steps": [{"centre_xy", "top_size_xy", "height_mm"}]}, where
/// top_size_xy is the flat top face (block footprint minus the chamfers).
struct GaugeBlockParams {
  Eigen::Vector3d base_size{44.0, 30.0, 5.0};       ///< mm, x, y, thickness
  std::vector<double> step_heights{1.0, 2.0, 4.0};  ///< mm above the base top, left to right
  Eigen::Vector2d block_size{10.0, 20.0};           ///< mm, footprint of each block
  double block_gap = 3.0;                           ///< mm between neighbouring blocks
  double chamfer = 0.2;  ///< mm edge break on all block edges (must be < every step height)
  /// Real lapped gauge blocks are mirror-like; "polished_metal" gives the shiny case.
  Material material = material_by_name("painted_metal");
};

/// Solder material of the BGA bumps: moderately shiny tin alloy after reflow.
[[nodiscard]] Material solder_material();

/// Board (top face z = 0) with a rows x cols grid of solder bumps as analytic spheres. Bump i
/// (row-major, row 0 at -y, col 0 at -x) sits at x = (col - (cols-1)/2) pitch,
/// y = (row - (rows-1)/2) pitch, centre z = board top + h_i - ball_radius, so the cap above the
/// board is exactly h_i high (h_i > ball_radius gives an overhang, as real collapsed balls have).
/// truth: {"board_top_z_mm", "ball_radius_mm", "pitch_mm", "rows", "cols",
///         "bump_heights_mm": [72], "bumps": [{"index", "row", "col", "centre_xy", "height_mm",
///         "present"}]}.
struct BgaParams {
  int rows = 8;
  int cols = 9;
  double pitch = 1.0;           ///< mm, 1.0 mm is a common BGA pitch
  double ball_radius = 0.3;     ///< mm (Ø0.6 ball)
  double nominal_height = 0.4;  ///< mm cap height above the board
  /// Per-bump heights (mm, row-major, rows*cols entries, each in [0, 2 ball_radius]; 0 = ball
  /// missing). Empty = all nominal.
  std::vector<double> bump_heights;
  Eigen::Vector3d board_size{16.0, 14.0, 1.2};  ///< mm
  Material board_material = material_by_name("pcb_green");
  Material ball_material = solder_material();
};

/// Polished coin: disc of `radius` x `thickness` (top field at z = 0) with a procedural relief
/// (a rim ring, a 5-pointed star and raised letters) `relief_height` above the field.
/// truth: {"top_z_mm", "radius_mm", "thickness_mm", "relief_height_mm", "features": [...]}.
struct CoinParams {
  double radius = 12.5;          ///< mm (Ø25)
  double thickness = 2.0;        ///< mm
  double relief_height = 0.15;   ///< mm above the field
  double relief_flank = 0.1;     ///< mm, width over which a feature's edge slopes down
  double mesh_edge = 0.05;       ///< mm triangle edge on the face (~1 camera pixel is 0.04 mm)
  std::string text = "INSPECT";  ///< raised letters below the star: A-Z, 0-9, space
  Material material = material_by_name("polished_metal");
};

/// Machined end cover: disc (top face z = 0, chamfered rim) with a central boss, a through bore
/// and a circle of chamfered through holes. The hidden bottom face is left out so the holes are
/// open. truth: {"top_z_mm", "radius_mm", "thickness_mm", "boss": {"radius_mm", "top_z_mm"},
/// "bore_radius_mm", "holes": [{"centre_xy", "radius_mm"}]}.
struct EndCoverParams {
  double radius = 18.0;              ///< mm (Ø36: fits the 39 mm field height)
  double thickness = 6.0;            ///< mm
  double edge_chamfer = 0.8;         ///< mm, 45 deg at the top outer edge
  double boss_radius = 8.0;          ///< mm
  double boss_height = 3.0;          ///< mm above the top face
  double boss_chamfer = 0.5;         ///< mm
  double bore_radius = 3.0;          ///< mm, central through bore (boss and disc)
  int bolt_holes = 4;                ///< 0 or >= 3, evenly spaced starting at 45 deg / count
  double bolt_circle_radius = 12.6;  ///< mm
  double bolt_hole_radius = 1.7;     ///< mm (M3 clearance)
  double bolt_hole_chamfer = 0.3;    ///< mm, 45 deg countersink
  int segments = 512;                ///< around the rim; other circles scale down (>= 64)
  Material material = material_by_name("painted_metal");
};

/// A mesh from disk, scaled so its largest bounding-box side is `size`, bounding box centred at
/// the origin, optionally turned so the file's +y becomes +z. truth: {"path", "scale",
/// "bounds_min", "bounds_max"}.
struct BunnyParams {
  /// Relative paths resolve against the working directory (build_scene(name)) or the scene
  /// file's folder. Empty = meshes/stanford-bunny.obj in the shared data folder named by
  /// INSPECT3D_DATA (core/data_dir.hpp; never guessed). Missing file -> InputError naming it.
  std::string path;
  double size = 40.0;  ///< mm
  bool y_up = true;    ///< the bunny's up axis is +y
  Material material = material_by_name("matte_plaster");
};

[[nodiscard]] Scene make_plane_scene(const PlaneParams& p);
[[nodiscard]] Scene make_sphere_scene(const SphereParams& p);
[[nodiscard]] Scene make_gauge_block_scene(const GaugeBlockParams& p);
[[nodiscard]] Scene make_bga_scene(const BgaParams& p);
[[nodiscard]] Scene make_coin_scene(const CoinParams& p);
[[nodiscard]] Scene make_end_cover_scene(const EndCoverParams& p);
/// `base_dir` resolves a relative p.path (empty = working directory).
[[nodiscard]] Scene make_bunny_scene(const BunnyParams& p,
                                     const std::filesystem::path& base_dir = {});

/// Names accepted by build_scene / "scene" objects, in the order listed above.
[[nodiscard]] std::vector<std::string> scene_names();

/// A named scene with its fields overridden by `params` (a JSON object of its Params struct's
/// fields; unknown fields -> InputError). `where`/`path` name the source in messages.
[[nodiscard]] Scene build_named_scene(const std::string& name, const nlohmann::json& params = {},
                                      const std::filesystem::path& base_dir = {},
                                      const std::string& where = "scene",
                                      const std::string& path = "params");

// ---- Scene files, typed ----------------------------------------------------------------------
struct BoxParams {
  Eigen::Vector3d size{20.0, 20.0, 5.0};  ///< mm
  double chamfer = 0.0;                   ///< mm
  Material material = material_by_name("matte_plaster");
};
struct CylinderParams {
  double radius = 10.0, height = 5.0;  ///< mm
  int segments = 256;
  ChamferParams chamfer;
  Material material = material_by_name("matte_plaster");
};
struct MeshFileParams {
  std::string path;     ///< as written in the file
  double scale = 1.0;   ///< applied before the pose
  bool centre = false;  ///< move the bounding-box centre to the origin before scaling
  Material material = material_by_name("matte_plaster");
};
struct NamedSceneParams {
  std::string scene;      ///< one of scene_names()
  nlohmann::json params;  ///< validated when the file is read
};
using SceneObjectShape = std::variant<PlaneParams, SphereParams, BoxParams, CylinderParams,
                                      MeshFileParams, NamedSceneParams>;
struct SceneObjectSpec {
  std::string name;
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
  SceneObjectShape shape;
};
struct SceneFile {
  std::string name;
  std::vector<SceneObjectSpec> objects;
  std::vector<DefectSpec> defects;
  std::filesystem::path base_dir;     ///< folder relative paths resolve against (not serialized)
  std::string source = "scene file";  ///< names the file in build-time messages (not serialized)
};

/// Parses and validates a scene file object. `where` names it in messages (the file path).
[[nodiscard]] SceneFile scene_file_from_json(const nlohmann::json& j, const std::string& where,
                                             const std::filesystem::path& base_dir);
[[nodiscard]] nlohmann::json scene_file_to_json(const SceneFile& file);
[[nodiscard]] SceneFile load_scene_file(const std::filesystem::path& path);
[[nodiscard]] Scene build_scene(const SceneFile& file);

/// A named scene (scene_names()) or a scene file (".json" or an existing file). Unknown name ->
/// InputError listing the known names.
[[nodiscard]] Scene build_scene(const std::string& name_or_json_path);

}  // namespace inspect3d::sim
