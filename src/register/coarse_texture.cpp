#include "inspect3d/register/coarse_texture.hpp"

#include <algorithm>
#include <bit>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <numeric>
#include <opencv2/calib3d.hpp>
#include <opencv2/core/eigen.hpp>

#include "inspect3d/core/error.hpp"

namespace inspect3d::reg {
namespace {

// Rows of a symmetric boolean matrix as 64-bit words: clique growth is then word-wise AND.
struct BitGraph {
  int n = 0;
  int words = 0;
  std::vector<std::uint64_t> bits;
  explicit BitGraph(int n_) : n(n_), words((n_ + 63) / 64), bits(size_t(n_) * words, 0) {}
  std::uint64_t* row(int i) { return bits.data() + size_t(i) * words; }
  [[nodiscard]] bool test(int i, int j) const {
    return (bits[size_t(i) * words + j / 64] >> (j % 64)) & 1u;
  }
  void set(int i, int j) {
    row(i)[j / 64] |= std::uint64_t{1} << (j % 64);
    row(j)[i / 64] |= std::uint64_t{1} << (i % 64);
  }
};

// Greedy clique from `seed`: visit the seed's neighbours by decreasing degree, add each one that
// agrees with every pair taken so far (the candidate set is the AND of the members' rows).
std::vector<int> grow_clique(BitGraph& g, const std::vector<int>& by_degree, int seed) {
  std::vector<std::uint64_t> candidates(g.row(seed), g.row(seed) + g.words);
  std::vector<int> clique{seed};
  for (int c : by_degree) {
    if (c == seed || !((candidates[c / 64] >> (c % 64)) & 1u)) continue;
    clique.push_back(c);
    const std::uint64_t* rc = g.row(c);
    for (int w = 0; w < g.words; ++w) candidates[w] &= rc[w];
  }
  std::sort(clique.begin(), clique.end());
  return clique;
}

double median(std::vector<double> v) {
  if (v.empty()) return 0.0;
  std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(v.size() / 2), v.end());
  return v[v.size() / 2];
}

RegistrationResult failed(const std::string& reason) {
  RegistrationResult r;
  r.status = RegistrationStatus::Failed;
  r.reason = reason;
  return r;
}

// EPnP in RANSAC (Lepetit 2009, the solver seed 000 names) -> target_from_source, with the source
// points centred first so OpenCV's arithmetic sees small numbers.
std::optional<Eigen::Isometry3d> epnp_pose(const std::vector<Eigen::Vector3d>& src,
                                           const std::vector<Eigen::Vector2d>& uv,
                                           const PosedDevice& camera,
                                           const TextureCoarseParams& params) {
  Eigen::Vector3d c = Eigen::Vector3d::Zero();
  for (const auto& p : src) c += p;
  c /= static_cast<double>(src.size());
  std::vector<cv::Point3d> obj;
  std::vector<cv::Point2d> img;
  for (size_t i = 0; i < src.size(); ++i) {
    obj.emplace_back(src[i].x() - c.x(), src[i].y() - c.y(), src[i].z() - c.z());
    img.emplace_back(uv[i].x(), uv[i].y());
  }
  cv::Mat K, dist(1, 5, CV_64F), rvec, tvec;
  cv::eigen2cv(camera.model.K, K);
  for (int k = 0; k < 5; ++k) dist.at<double>(k) = camera.model.distortion[k];
  std::vector<int> inl;
  const bool ok = cv::solvePnPRansac(obj, img, K, dist, rvec, tvec, false, params.epnp_iterations,
                                     static_cast<float>(params.epnp_reprojection_px), 0.999, inl,
                                     cv::SOLVEPNP_EPNP);
  if (!ok) return std::nullopt;
  cv::Mat R;
  cv::Rodrigues(rvec, R);
  Eigen::Matrix3d Re;
  Eigen::Vector3d te;
  cv::cv2eigen(R, Re);
  cv::cv2eigen(tvec, te);
  Eigen::Isometry3d cam_from_source = Eigen::Isometry3d::Identity();
  cam_from_source.linear() = Re;
  cam_from_source.translation() = te - Re * c;  // undo the centring: x_cam = R (x - c) + t
  return camera.dev_from_world.inverse() * cam_from_source;
}

}  // namespace

std::vector<int> consistent_pairs(std::span<const Eigen::Vector3d> source,
                                  std::span<const Eigen::Vector3d> target,
                                  std::span<const double> source_sigma_mm,
                                  std::span<const double> target_sigma_mm,
                                  const ConsistencyParams& params) {
  const int n = static_cast<int>(std::min<size_t>(
      {source.size(), target.size(), static_cast<size_t>(std::max(params.max_pairs, 0))}));
  const auto var = [&](std::span<const double> s, int i) {
    const double v = i < static_cast<int>(s.size()) ? s[i] : 0.0;
    const double m = std::max(v, params.min_sigma_mm);
    return m * m;
  };
  BitGraph g(n);
  std::vector<int> degree(n, 0);
  for (int i = 0; i < n; ++i) {
    for (int j = i + 1; j < n; ++j) {
      const double ds = (source[i] - source[j]).norm(), dt = (target[i] - target[j]).norm();
      const double sigma = std::sqrt(var(source_sigma_mm, i) + var(source_sigma_mm, j) +
                                     var(target_sigma_mm, i) + var(target_sigma_mm, j));
      if (std::abs(ds - dt) <= params.n_sigma * sigma + params.relative * std::max(ds, dt)) {
        g.set(i, j);
        ++degree[i];
        ++degree[j];
      }
    }
  }
  std::vector<int> by_degree(n);
  std::iota(by_degree.begin(), by_degree.end(), 0);
  std::stable_sort(by_degree.begin(), by_degree.end(),
                   [&](int a, int b) { return degree[a] > degree[b]; });
  std::vector<int> best;
  for (int s = 0; s < std::min(params.seeds, n); ++s) {
    std::vector<int> clique = grow_clique(g, by_degree, by_degree[s]);
    if (clique.size() > best.size()) best = std::move(clique);
  }
  return best;
}

TextureCoarseResult coarse_from_texture(const ViewFeatures& source, const ViewFeatures& target,
                                        const PosedDevice& target_camera,
                                        const TextureCoarseParams& params) {
  const std::vector<FeatureMatch> matches = match_features(source, target, params.match);
  return coarse_from_matches(source, target, matches, target_camera, params);
}

TextureCoarseResult coarse_from_matches(const ViewFeatures& source, const ViewFeatures& target,
                                        std::span<const FeatureMatch> matches_in,
                                        const PosedDevice& target_camera,
                                        const TextureCoarseParams& params) {
  const auto t0 = std::chrono::steady_clock::now();
  std::vector<FeatureMatch> matches(matches_in.begin(), matches_in.end());
  for (const FeatureMatch& m : matches) {
    if (m.source < 0 || m.source >= static_cast<int>(source.size()) || m.target < 0 ||
        m.target >= static_cast<int>(target.size())) {
      throw InputError("coarse_from_matches: match (" + std::to_string(m.source) + ", " +
                       std::to_string(m.target) + ") outside the features");
    }
  }
  // The graph is O(n^2): keep the most distinctive pairs (smallest descriptor distance).
  std::stable_sort(
      matches.begin(), matches.end(),
      [](const FeatureMatch& a, const FeatureMatch& b) { return a.distance < b.distance; });
  if (static_cast<int>(matches.size()) > params.consistency.max_pairs) {
    matches.resize(static_cast<size_t>(std::max(params.consistency.max_pairs, 0)));
  }
  TextureCoarseResult out;
  out.matches = static_cast<int>(matches.size());
  std::vector<Eigen::Vector3d> s, t;
  std::vector<double> ss, ts;
  for (const FeatureMatch& m : matches) {
    s.push_back(source.p_in_cloud[m.source]);
    t.push_back(target.p_in_cloud[m.target]);
    ss.push_back(source.sigma_mm[m.source]);
    ts.push_back(target.sigma_mm[m.target]);
  }
  const std::vector<int> keep = consistent_pairs(s, t, ss, ts, params.consistency);
  out.consistent = static_cast<int>(keep.size());
  const auto finish = [&](RegistrationResult r) {
    r.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    out.registration = std::move(r);
    return out;
  };
  if (out.consistent < params.min_inliers) {
    return finish(failed("only " + std::to_string(out.consistent) + " of " +
                         std::to_string(out.matches) +
                         " feature pairs are distance-consistent (need " +
                         std::to_string(params.min_inliers) + ")"));
  }
  std::vector<Eigen::Vector3d> ks, kt;
  std::vector<Eigen::Vector2d> kuv;
  std::vector<double> sig;
  for (int k : keep) {
    ks.push_back(s[k]);
    kt.push_back(t[k]);
    kuv.push_back(target.uv[matches[k].target]);
    sig.push_back(
        std::sqrt(std::max(ss[k] * ss[k] + ts[k] * ts[k],
                           2 * params.consistency.min_sigma_mm * params.consistency.min_sigma_mm)));
  }
  KabschRansacParams rp = params.ransac;
  if (rp.inlier_threshold_mm <= 0) rp.inlier_threshold_mm = 3.0 * median(sig);
  std::optional<Eigen::Isometry3d> pose;
  int iterations = 0;
  if (params.method == TexturePoseMethod::Epnp) {
    pose = epnp_pose(ks, kuv, target_camera, params);
    iterations = params.epnp_iterations;
  } else {
    const KabschRansacResult kr = kabsch_ransac(ks, kt, rp);
    if (kr.found) pose = kr.target_from_source;
    iterations = kr.iterations;
  }
  if (!pose) return finish(failed("no pose hypothesis from the consistent pairs"));
  // Least-squares refit on the 3D inliers of the hypothesis (double, centred: kabsch()).
  for (int pass = 0; pass < 2; ++pass) {
    const std::vector<int> in = pair_inliers(ks, kt, *pose, rp.inlier_threshold_mm);
    std::vector<Eigen::Vector3d> a, b;
    for (int i : in) {
      a.push_back(ks[i]);
      b.push_back(kt[i]);
    }
    if (const auto refit = kabsch(a, b)) pose = *refit;
  }
  RegistrationResult r;
  const std::vector<int> in =
      pair_inliers(ks, kt, *pose, rp.inlier_threshold_mm, &r.inlier_rmse_mm);
  for (int i : in) out.inliers.push_back(matches[keep[i]]);
  r.target_from_source = *pose;
  r.iterations = iterations;
  r.correspondences = in.size();
  r.fitness = static_cast<double>(in.size()) / std::max(out.matches, 1);
  r.converged = true;
  if (static_cast<int>(in.size()) < params.min_inliers) {
    r.status = RegistrationStatus::Failed;
    r.reason = "only " + std::to_string(in.size()) + " pairs within " +
               std::to_string(rp.inlier_threshold_mm) + " mm of the pose (need " +
               std::to_string(params.min_inliers) + ")";
  } else {
    r.status = RegistrationStatus::Ok;
  }
  return finish(std::move(r));
}

}  // namespace inspect3d::reg
