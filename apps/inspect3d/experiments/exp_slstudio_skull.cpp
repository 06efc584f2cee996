// Experiment slstudio_skull: end to end on SLStudio's Gray-code skull scan (shared/data README
// sec. 2; manifest data/real/slstudio-skull_gray with the calibration.xml rig). Our decode +
// triangulation (sl::reconstruct, the path of `inspect3d reconstruct --frame camera`) against
// SLStudio's own output skull_gray/pointCloud.mat (xyz in mm, camera frame, NaN = no point).
//
// SLStudio's cloud lies on the undistorted camera pixel grid and ours on the distorted one, so
// the clouds are compared by nearest-neighbour distance (nanoflann KD-tree), both ways. Variants
// separate the two known model differences (README sec. 2): SLStudio's shading mask S > 20
// (ours: white - black >= 5 DN by default) and its ray-plane triangulation without projector
// distortion (ours uses the rig's kp, k1 = -0.0315). SLStudio also resolves the unprojected LSB
// by carrying bit 1 into bit 0 ({2,3} -> 3, {4,5} -> 4), i.e. +-0.5 projector px about the pair
// centre that our decoder reports: that alone is ~+-0.2 mm in depth here.
#include <algorithm>
#include <array>
#include <cmath>
#include <nanoflann.hpp>
#include <nlohmann/json.hpp>

#include "exp_common.hpp"
#include "exp_real_data.hpp"
#include "experiment.hpp"
#include "inspect3d/core/capture.hpp"
#include "inspect3d/core/error.hpp"
#include "inspect3d/core/mat_file.hpp"
#include "inspect3d/sl/reconstruct.hpp"

namespace inspect3d::cli {

namespace {

namespace fs = std::filesystem;
using nlohmann::json;
using Points = std::vector<Eigen::Vector3d>;

/// nanoflann dataset adaptor over a point vector (the index does not own the data).
struct PointsAdaptor {
  const Points& pts;
  [[nodiscard]] size_t kdtree_get_point_count() const { return pts.size(); }
  [[nodiscard]] double kdtree_get_pt(size_t i, size_t d) const { return pts[i][d]; }
  template <class Box>
  bool kdtree_get_bbox(Box&) const {
    return false;
  }
};
using KdTree =
    nanoflann::KDTreeSingleIndexAdaptor<nanoflann::L2_Simple_Adaptor<double, PointsAdaptor>,
                                        PointsAdaptor, 3>;

/// Distance from each of `from` to its nearest neighbour in `to`, mm.
std::vector<double> nearest_distances(const Points& from, const Points& to) {
  const PointsAdaptor adaptor{to};
  const KdTree tree(3, adaptor, nanoflann::KDTreeSingleIndexAdaptorParams(10));
  std::vector<double> d(from.size());
  for (size_t i = 0; i < from.size(); ++i) {
    std::uint32_t idx = 0;
    double d2 = 0.0;
    tree.knnSearch(from[i].data(), 1, &idx, &d2);
    d[i] = std::sqrt(d2);
  }
  return d;
}

double quantile(std::vector<double> v, double q) {  // nearest rank on the sorted values
  if (v.empty()) return NAN;
  const size_t k = std::min(v.size() - 1, static_cast<size_t>(std::lround(q * (v.size() - 1))));
  std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(k), v.end());
  return v[k];
}

json distance_json(const std::vector<double>& d) {
  size_t within_1mm = 0;
  for (double x : d) within_1mm += x < 1.0;
  return {
      {"n", d.size()},
      {"median_distance_mm", exp::round_to(quantile(d, 0.5), 4)},
      {"p90_distance_mm", exp::round_to(quantile(d, 0.9), 4)},
      {"p99_distance_mm", exp::round_to(quantile(d, 0.99), 4)},
      {"fraction_below_1mm", d.empty() ? NAN : exp::round_to(double(within_1mm) / d.size(), 4)}};
}

json cloud_json(const Points& p) {
  double lo = INFINITY, hi = -INFINITY;
  for (const auto& x : p) lo = std::min(lo, x.z()), hi = std::max(hi, x.z());
  return {
      {"points", p.size()}, {"z_min_mm", exp::round_to(lo, 2)}, {"z_max_mm", exp::round_to(hi, 2)}};
}

/// SLStudio's valid points (xyz: rows x cols x 3, column-major, NaN = none) and mean texture.
Points slstudio_points(const MatFile& mat, double& mean_texture_dn) {
  const MatArray& xyz = mat.at("xyz");
  const MatArray& c = mat.at("c");
  if (xyz.type != MatClass::Double || xyz.dims.size() != 3 || xyz.dims[2] != 3)
    throw input_error(mat.path, "xyz", "expected a rows x cols x 3 double array");
  if (c.type != MatClass::UInt8 || c.dims.size() != 2 || c.dims[0] != xyz.dims[0] ||
      c.dims[1] != xyz.dims[1])
    throw input_error(mat.path, "c", "expected a rows x cols uint8 array the size of xyz");
  Points pts;
  double tex = 0.0;
  for (size_t col = 0; col < xyz.dims[1]; ++col)
    for (size_t row = 0; row < xyz.dims[0]; ++row) {
      const Eigen::Vector3d p(xyz.doubles[xyz.index(row, col, 0)],
                              xyz.doubles[xyz.index(row, col, 1)],
                              xyz.doubles[xyz.index(row, col, 2)]);
      if (!p.allFinite()) continue;
      pts.push_back(p);
      tex += c.uint8s[c.index(row, col)];
    }
  mean_texture_dn = pts.empty() ? NAN : tex / pts.size();
  return pts;
}

struct Variant {
  std::string name, description;
  double min_modulation_dn;  ///< white - black mask, DN (SLStudio: S > 20)
  double gray_min_diff_dn;   ///< weak-bit rejection; 0 = read every bit as is (as SLStudio)
  bool projector_distortion;
};

// `cap` is the loaded capture; its projector distortion is set to `kp` or zero for the variant.
json run_variant(Capture& cap, const std::array<double, 5>& kp, const Variant& v,
                 const Points& theirs, sl::RayCache& cache, const ExperimentOptions& o) {
  exp::log_line(o, "skull: reconstructing (" + v.name + ")...");
  cap.manifest.rig.projector.device.model.distortion =
      v.projector_distortion ? kp : std::array<double, 5>{};
  sl::ReconstructParams p;
  p.decode.min_modulation_dn = v.min_modulation_dn;
  p.decode.gray_min_diff_dn = v.gray_min_diff_dn;
  p.triangulation.frame = sl::CloudFrame::Camera;
  const auto start = std::chrono::steady_clock::now();
  const sl::ReconstructResult r = sl::reconstruct(cap, p, cache);
  const double ms = exp::elapsed_ms(start);
  if (!r.ok()) return {{"name", v.name}, {"status", r.status}};
  const Points ours = exp::cloud_points(r.cameras.front().cloud);
  json j = {{"name", v.name},
            {"description", v.description},
            {"min_modulation_dn", v.min_modulation_dn},
            {"gray_min_diff_dn", p.decode.gray_min_diff_dn},
            {"projector_distortion", v.projector_distortion},
            {"decoded_pixels", r.cameras.front().stats.decoded},
            {"cloud", cloud_json(ours)},
            {"ours_to_slstudio", distance_json(nearest_distances(ours, theirs))},
            {"slstudio_to_ours", distance_json(nearest_distances(theirs, ours))},
            {"reconstruct_ms", exp::round_to(ms, 1)}};
  return j;
}

json run_slstudio_skull(const ExperimentOptions& o) {
  const fs::path dir = exp::real_capture_dir(o, "slstudio-skull_gray");
  const fs::path mat_path = data_file(o.data, "structured-light/slstudio/skull_gray/pointCloud.mat",
                                      "experiment slstudio_skull");
  exp::log_line(o, "reading " + mat_path.string() + "...");
  const auto start = std::chrono::steady_clock::now();
  const MatFile mat = read_mat_file(mat_path, {"xyz", "c"});
  const double mat_ms = exp::elapsed_ms(start);
  double mean_texture = NAN;
  const Points theirs = slstudio_points(mat, mean_texture);
  Capture cap = load_capture(dir);
  const std::array<double, 5> kp = cap.manifest.rig.projector.device.model.distortion;
  json result;
  result["capture"] = dir.string();
  result["slstudio"] = cloud_json(theirs);
  result["slstudio"]["file"] = mat_path.string();
  result["slstudio"]["mean_texture_dn"] = exp::round_to(mean_texture, 2);
  result["slstudio"]["mat_read_ms"] = exp::round_to(mat_ms, 1);
  // --quick changes nothing: the whole run takes ~10 s.
  const std::vector<Variant> variants = {
      {"default", "inspect3d reconstruct --frame camera defaults", 5.0, 5.0, true},
      {"slstudio_mask", "shading mask white - black > 20 DN as SLStudio", 20.5, 5.0, true},
      {"slstudio_model", "mask > 20 DN, no projector distortion (SLStudio's triangulation)", 20.5,
       5.0, false},
      {"slstudio_all_bits",
       "as slstudio_model, and no weak-bit rejection (SLStudio reads every bit as is)", 20.5, 0.0,
       false}};
  sl::RayCache cache;
  result["variants"] = json::array();
  for (const Variant& v : variants)
    result["variants"].push_back(run_variant(cap, kp, v, theirs, cache, o));
  return result;
}

}  // namespace

Experiment slstudio_skull_experiment() {
  return {"slstudio_skull",
          "Real SLStudio skull (Gray): decode + triangulate vs SLStudio's pointCloud.mat (NN mm)",
          run_slstudio_skull};
}

}  // namespace inspect3d::cli
