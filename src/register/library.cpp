// Standard library: builders (scan keyframes, rendered CAD keyframes), pose planning, memory
// accounting and retrieval (Qian2021 inspection step 1).
#include "inspect3d/register/library.hpp"

#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>
#include <string>

#include "inspect3d/cloud/normals.hpp"
#include "inspect3d/cloud/transform.hpp"
#include "inspect3d/cloud/voxel.hpp"
#include "inspect3d/core/error.hpp"
#include "library_internal.hpp"

namespace inspect3d::reg {
namespace {

size_t cloud_bytes(const PointCloud& c) {
  size_t b = c.positions.size() * sizeof(Eigen::Vector3f) +
             c.normals.size() * sizeof(Eigen::Vector3f) + c.colors.size() * 3 + c.valid.size();
  for (const ScalarField& s : c.scalars) b += s.values.size() * sizeof(float);
  return b;
}

size_t feature_bytes(const ViewFeatures& f) {
  return f.uv.size() * sizeof(Eigen::Vector2d) + f.p_in_cloud.size() * sizeof(Eigen::Vector3d) +
         f.sigma_mm.size() * sizeof(double) + f.descriptors.total() * f.descriptors.elemSize();
}

// Texture image I_i and its cached ORB/SIFT features, lifted through the keyframe's own cloud.
void extract_keyframe_features(LibraryKeyframe& kf, const PointCloud& cloud,
                               const LibraryParams& params) {
  kf.image = texture_image(cloud, params.sift.texture_field);
  kf.orb = extract_features(kf.image, cloud, params.orb);
  kf.sift = extract_features(kf.image, cloud, params.sift);
}

// A rotation taking the part direction `d` (unit) to world +z, the part's x axis (or y, when d is
// nearly x) projected into the image plane as the image's first axis: a fixed, repeatable roll.
Eigen::Matrix3d facing_camera(const Eigen::Vector3d& d) {
  const Eigen::Vector3d a =
      std::abs(d.x()) < 0.9 ? Eigen::Vector3d::UnitX() : Eigen::Vector3d::UnitY();
  const Eigen::Vector3d r1 = (a - a.dot(d) * d).normalized();
  const Eigen::Vector3d r2 = d.cross(r1);  // right-handed rows: r1 x r2 = d
  Eigen::Matrix3d R;
  R.row(0) = r1.transpose();
  R.row(1) = r2.transpose();
  R.row(2) = d.transpose();
  return R;
}

// Fewer valid pixels than this: no usable texture features, and most likely a unit mistake.
constexpr size_t kMinKeyframePixels = 1000;

InputError too_small_in_view(const TriangleMesh& mesh, const PointCloud& cloud, size_t k) {
  const Eigen::Vector3f size = mesh.bounds().sizes();
  return input_error("build_library_from_mesh", "keyframes[" + std::to_string(k) + "]",
                     "the part covers only " + std::to_string(cloud.count_valid()) +
                         " pixels of the camera at this pose (mesh bounding box " +
                         std::to_string(size.x()) + " x " + std::to_string(size.y()) + " x " +
                         std::to_string(size.z()) + " mm): is the mesh in mm and in the view?");
}

// Isolated pixels get NaN normals (< 3 neighbours): useless to point-to-plane ICP on the model.
void drop_points_without_normal(PointCloud& c) {
  if (c.valid.empty()) c.valid.assign(c.size(), 1);
  for (size_t i = 0; i < c.size(); ++i)
    if (!c.normals[i].allFinite()) c.valid[i] = 0;
}

}  // namespace

size_t StandardLibrary::memory_bytes() const {
  size_t b = cloud_bytes(model);
  for (const LibraryKeyframe& kf : keyframes)
    b += kf.image.pixels.size() + feature_bytes(kf.orb) + feature_bytes(kf.sift) + sizeof(kf);
  if (reference_mesh)
    b += reference_mesh->vertices.size() * sizeof(Eigen::Vector3f) +
         reference_mesh->triangles.size() * sizeof(Eigen::Vector3i);
  return b;
}

StandardLibrary build_library_from_keyframes(
    const std::vector<View>& views, const std::vector<int>& keyframes,
    const std::vector<Eigen::Isometry3d>& model_from_keyframe, const PointCloud& model,
    const LibraryParams& params) {
  const std::string where = "build_library_from_keyframes";
  if (keyframes.empty()) throw input_error(where, "keyframes", "no keyframe given");
  if (keyframes.size() != model_from_keyframe.size())
    throw input_error(where, "model_from_keyframe",
                      std::to_string(model_from_keyframe.size()) + " poses for " +
                          std::to_string(keyframes.size()) + " keyframes");
  if (model.count_valid() == 0) throw input_error(where, "model", "no valid point");
  StandardLibrary lib;
  lib.model = model;
  lib.keyframes.resize(keyframes.size());
  for (size_t i = 0; i < keyframes.size(); ++i) {
    const int v = keyframes[i];
    const std::string field = "keyframes[" + std::to_string(i) + "]";
    if (v < 0 || v >= static_cast<int>(views.size()))
      throw input_error(where, field,
                        "view index " + std::to_string(v) + " outside the " +
                            std::to_string(views.size()) + " views");
    const View& view = views[static_cast<size_t>(v)];
    if (!view.has_texture())
      throw input_error(view.name, "texture",
                        "a library keyframe needs an organized textured view");
    LibraryKeyframe& kf = lib.keyframes[i];
    kf.id = v;
    kf.image_file = library_detail::keyframe_stem(i) + ".png";
    kf.keyframe_from_model = model_from_keyframe[i].inverse();
    kf.camera = view.camera;
    extract_keyframe_features(kf, view.cloud, params);
  }
  lib.info["source"] = "scan";
  nlohmann::json views_json = nlohmann::json::array();
  for (int v : keyframes) views_json.push_back(views[static_cast<size_t>(v)].name);
  lib.info["keyframe_views"] = views_json;
  return lib;
}

std::vector<Eigen::Isometry3d> plan_library_poses(int count, const Eigen::Vector3d& part_centre) {
  if (count < 1) throw input_error("plan_library_poses", "count", std::to_string(count) + " < 1");
  // Fibonacci spiral (golden angle steps): near-uniform directions, z from +1 (top) to -1.
  const double golden = M_PI * (3.0 - std::sqrt(5.0));
  std::vector<Eigen::Isometry3d> poses;
  for (int k = 0; k < count; ++k) {
    const double z = count == 1 ? 1.0 : 1.0 - 2.0 * (k + 0.5) / count;
    const double r = std::sqrt(std::max(0.0, 1.0 - z * z)), phi = k * golden;
    Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
    T.linear() = facing_camera(Eigen::Vector3d(r * std::cos(phi), r * std::sin(phi), z));
    T.translation() = -(T.linear() * part_centre);  // part_centre held at the world origin
    poses.push_back(T);
  }
  return poses;
}

StandardLibrary build_library_from_rendered(const TriangleMesh& mesh,
                                            std::vector<RenderedKeyframe> rendered,
                                            const MeshLibraryParams& params) {
  const std::string where = "build_library_from_mesh";
  if (mesh.empty()) throw input_error(where, "mesh", "no triangles");
  if (rendered.empty()) throw input_error(where, "keyframes", "no keyframe");
  StandardLibrary lib;
  std::vector<PointCloud> in_model;
  lib.keyframes.resize(rendered.size());
  for (size_t k = 0; k < rendered.size(); ++k) {
    RenderedKeyframe& r = rendered[k];
    if (r.cloud.count_valid() < kMinKeyframePixels) throw too_small_in_view(mesh, r.cloud, k);
    LibraryKeyframe& kf = lib.keyframes[k];
    kf.id = static_cast<int>(k);
    kf.image_file = library_detail::keyframe_stem(k) + ".png";
    kf.keyframe_from_model = r.world_from_part;
    kf.camera = r.camera;
    extract_keyframe_features(kf, r.cloud, params.features);
    cloud::NormalParams np;
    np.viewpoint = r.camera.centre_in_world();
    cloud::estimate_normals(r.cloud, np);
    drop_points_without_normal(r.cloud);
    PointCloud pts = r.cloud.valid_points();
    pts.scalars.clear();  // texture and noise of one view mean nothing for the fused model
    in_model.push_back(cloud::transformed(pts, r.world_from_part.inverse()));
  }
  cloud::VoxelParams vp;
  vp.voxel_mm = params.model_voxel_mm;
  vp.mode = cloud::VoxelMode::kBarycentric;
  lib.model = cloud::voxel_downsample(cloud::merge(in_model), vp).cloud;
  lib.reference_mesh = mesh;
  lib.info["source"] = "mesh";
  lib.info["model_voxel_mm"] = params.model_voxel_mm;
  lib.info["texture"] =
      params.texture.kind == sim::SolidTexture::Kind::Speckle ? "speckle" : "none";
  lib.info["material"] = params.material;
  return lib;
}

std::vector<RetrievalCandidate> retrieve(const StandardLibrary& lib,
                                         const ViewFeatures& orb_of_view,
                                         const MatchParams& params) {
  if (orb_of_view.type != FeatureType::Orb)
    throw input_error("retrieve", "orb_of_view.type", "expected ORB features of the view");
  std::vector<RetrievalCandidate> ranked(lib.keyframes.size());
  // Each keyframe's count is written to its own slot: the ranking does not depend on threads.
  tbb::parallel_for(size_t{0}, lib.keyframes.size(), [&](size_t i) {
    const LibraryKeyframe& kf = lib.keyframes[i];
    ranked[i] = {kf.id, static_cast<int>(i), orb_match_count(orb_of_view, kf.orb, params)};
  });
  std::stable_sort(ranked.begin(), ranked.end(),
                   [](const RetrievalCandidate& a, const RetrievalCandidate& b) {
                     return a.matches > b.matches;
                   });
  return ranked;
}

}  // namespace inspect3d::reg
