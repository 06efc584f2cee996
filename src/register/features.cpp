#include "inspect3d/register/features.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <opencv2/core.hpp>
#include <opencv2/features2d.hpp>
#include <opencv2/imgproc.hpp>
#include <optional>

#include "inspect3d/core/error.hpp"

namespace inspect3d::reg {
namespace {

// Percentile stretch shared by texture_image and to_u8: robust to a few saturated pixels.
ImageU8 stretch_to_u8(int width, int height, const float* values) {
  ImageU8 out(width, height, 0);
  std::vector<float> finite;
  finite.reserve(out.size());
  for (size_t i = 0; i < out.size(); ++i) {
    if (std::isfinite(values[i])) finite.push_back(values[i]);
  }
  if (finite.empty()) return out;
  const auto at = [&](double q) {
    const size_t k = static_cast<size_t>(q * static_cast<double>(finite.size() - 1));
    std::nth_element(finite.begin(), finite.begin() + static_cast<std::ptrdiff_t>(k), finite.end());
    return finite[k];
  };
  const float lo = at(0.01), hi = at(0.99);
  const float scale = hi > lo ? 255.0f / (hi - lo) : 0.0f;
  for (size_t i = 0; i < out.size(); ++i) {
    const float v = std::isfinite(values[i]) ? (values[i] - lo) * scale : 0.0f;
    out.pixels[i] = static_cast<std::uint8_t>(std::clamp(v, 0.0f, 255.0f) + 0.5f);
  }
  return out;
}

// Read-only access to the organized grid, with validity and finiteness in one test.
struct Grid {
  const PointCloud& cloud;
  [[nodiscard]] bool ok(int x, int y) const {
    if (x < 0 || y < 0 || x >= cloud.width || y >= cloud.height) return false;
    const size_t i = static_cast<size_t>(y) * cloud.width + x;
    return cloud.is_valid(i) && cloud.positions[i].allFinite();
  }
  [[nodiscard]] Eigen::Vector3d p(int x, int y) const {
    return cloud.positions[static_cast<size_t>(y) * cloud.width + x].cast<double>();
  }
  // Mean distance to the valid 4-neighbours: the metric size of one pixel here (0 if isolated).
  [[nodiscard]] double footprint(int x, int y) const {
    static constexpr int dx[4] = {1, -1, 0, 0}, dy[4] = {0, 0, 1, -1};
    double sum = 0.0;
    int n = 0;
    for (int k = 0; k < 4; ++k) {
      if (ok(x + dx[k], y + dy[k])) {
        sum += (p(x + dx[k], y + dy[k]) - p(x, y)).norm();
        ++n;
      }
    }
    return n ? sum / n : 0.0;
  }
};

struct Lifted {
  Eigen::Vector3d p;
  int x = 0, y = 0;  ///< grid pixel the sigma is read at
};

// Bilinear interpolation of the 3D grid at (u, v) when the four corners lie on one surface;
// otherwise the nearest valid pixel (never a point smeared across a depth edge).
std::optional<Lifted> lift(const Grid& g, double u, double v, const FeatureParams& params) {
  const int x0 = static_cast<int>(std::floor(u)), y0 = static_cast<int>(std::floor(v));
  if (g.ok(x0, y0) && g.ok(x0 + 1, y0) && g.ok(x0, y0 + 1) && g.ok(x0 + 1, y0 + 1)) {
    const Eigen::Vector3d p00 = g.p(x0, y0), p10 = g.p(x0 + 1, y0), p01 = g.p(x0, y0 + 1),
                          p11 = g.p(x0 + 1, y0 + 1);
    const double jump =
        params.max_depth_jump_mm > 0 ? params.max_depth_jump_mm : 10.0 * g.footprint(x0, y0);
    const double spread = std::max({(p11 - p00).norm(), (p10 - p01).norm()});
    if (spread <= jump) {
      const double fx = u - x0, fy = v - y0;
      const Eigen::Vector3d p =
          (1 - fy) * ((1 - fx) * p00 + fx * p10) + fy * ((1 - fx) * p01 + fx * p11);
      return Lifted{p, static_cast<int>(std::lround(u)), static_cast<int>(std::lround(v))};
    }
  }
  const int xc = static_cast<int>(std::lround(u)), yc = static_cast<int>(std::lround(v));
  std::optional<Lifted> best;
  double best_d2 = 1e300;
  const int r = params.nearest_search_px;
  for (int y = yc - r; y <= yc + r; ++y) {
    for (int x = xc - r; x <= xc + r; ++x) {
      const double d2 = (x - u) * (x - u) + (y - v) * (y - v);
      if (g.ok(x, y) && d2 < best_d2) {
        best_d2 = d2;
        best = Lifted{g.p(x, y), x, y};
      }
    }
  }
  return best;
}

cv::Ptr<cv::Feature2D> make_detector(const FeatureParams& params) {
  if (params.type == FeatureType::Orb) return cv::ORB::create(params.max_features);
  return cv::SIFT::create(params.max_features);
}

// Keypoints and descriptors at params.detect_scale; the mask shrinks with the image, a small
// pixel valid only where all the pixels it averages are.
// Returns the scale actually used per axis (the small image's size is rounded).
Eigen::Vector2d detect(const cv::Mat& img, const cv::Mat& mask, const FeatureParams& params,
                       std::vector<cv::KeyPoint>& keypoints, cv::Mat& descriptors) {
  const double s = params.detect_scale;
  if (!(s > 0.0 && s <= 1.0))
    throw InputError("FeatureParams.detect_scale must be in (0, 1], got " + std::to_string(s));
  if (s == 1.0) {
    make_detector(params)->detectAndCompute(img, mask, keypoints, descriptors);
    return {1.0, 1.0};
  }
  const cv::Size size(std::max(1, static_cast<int>(std::lround(img.cols * s))),
                      std::max(1, static_cast<int>(std::lround(img.rows * s))));
  cv::Mat small, small_mask;
  cv::resize(img, small, size, 0, 0, cv::INTER_AREA);
  cv::resize(mask, small_mask, size, 0, 0, cv::INTER_AREA);
  cv::threshold(small_mask, small_mask, 254, 255, cv::THRESH_BINARY);
  make_detector(params)->detectAndCompute(small, small_mask, keypoints, descriptors);
  return {static_cast<double>(size.width) / img.cols, static_cast<double>(size.height) / img.rows};
}

// The two nearest targets of every source descriptor and the nearest source of every target,
// from one pass over the distance matrix. The distances come from cv::batchDistance, the function
// cv::BFMatcher's knnMatch / match call, and ties go to the lower index as there, so the result
// is BFMatcher's (tests/inspect/feature_matching_test.cpp compares them): the forward k = 2
// search and the backward search of the mutual test no longer compute every distance twice.
struct NearestPairs {
  std::vector<int> best, second;        ///< per source row; -1 = none
  std::vector<float> best_d, second_d;  ///< their distances (L2, or Hamming as a float)
  std::vector<int> backward;            ///< per target row: the nearest source row
};

template <typename T>
void scan_block(const cv::Mat& dist, int row0, NearestPairs& nn, std::vector<T>& back_d) {
  for (int r = 0; r < dist.rows; ++r) {
    const T* d = dist.ptr<T>(r);
    const size_t i = static_cast<size_t>(row0 + r);
    T d1 = std::numeric_limits<T>::max(), d2 = d1;
    int j1 = -1, j2 = -1;
    for (int j = 0; j < dist.cols; ++j) {
      if (d[j] < d2) {  // strict: an equal later one does not displace an earlier one
        if (d[j] < d1) {
          d2 = d1, j2 = j1;
          d1 = d[j], j1 = j;
        } else {
          d2 = d[j], j2 = j;
        }
      }
      if (d[j] < back_d[static_cast<size_t>(j)]) {
        back_d[static_cast<size_t>(j)] = d[j];
        nn.backward[static_cast<size_t>(j)] = row0 + r;
      }
    }
    nn.best[i] = j1, nn.second[i] = j2;
    nn.best_d[i] = static_cast<float>(d1), nn.second_d[i] = static_cast<float>(d2);
  }
}

NearestPairs nearest_pairs(const cv::Mat& source, const cv::Mat& target, bool hamming) {
  const size_t n = static_cast<size_t>(source.rows), m = static_cast<size_t>(target.rows);
  NearestPairs nn{std::vector<int>(n, -1), std::vector<int>(n, -1), std::vector<float>(n),
                  std::vector<float>(n), std::vector<int>(m, -1)};
  std::vector<float> back_f(hamming ? 0 : m, std::numeric_limits<float>::max());
  std::vector<int> back_i(hamming ? m : 0, std::numeric_limits<int>::max());
  // Blocks of rows keep the distances in cache (256 x 2000 floats = 2 MB); batchDistance runs
  // each block's rows in parallel, the block's scan is serial so the ties stay ordered.
  constexpr int kBlock = 256;
  cv::Mat dist;
  for (int r0 = 0; r0 < source.rows; r0 += kBlock) {
    const cv::Mat rows = source.rowRange(r0, std::min(source.rows, r0 + kBlock));
    cv::batchDistance(rows, target, dist, hamming ? CV_32S : CV_32F, cv::noArray(),
                      hamming ? cv::NORM_HAMMING : cv::NORM_L2);
    if (hamming)
      scan_block<int>(dist, r0, nn, back_i);
    else
      scan_block<float>(dist, r0, nn, back_f);
  }
  return nn;
}

}  // namespace

ImageU8 texture_image(const PointCloud& view, const std::string& field) {
  if (!view.organized()) {
    throw InputError("texture_image: cloud is not organized (height " +
                     std::to_string(view.height) + ")");
  }
  const ScalarField* tex = view.scalar(field);
  if (!tex || tex->values.size() != view.size()) {
    throw InputError("texture_image: scalar field '" + field + "' missing or of wrong size");
  }
  return stretch_to_u8(view.width, view.height, tex->values.data());
}

ImageU8 to_u8(const ImageF& image) {
  return stretch_to_u8(image.width, image.height, image.pixels.data());
}

ViewFeatures extract_features(const ImageU8& image, const PointCloud& view,
                              const FeatureParams& params) {
  if (!view.organized() || !image.same_size(view.width, view.height) || image.empty()) {
    throw InputError("extract_features: image " + std::to_string(image.width) + "x" +
                     std::to_string(image.height) + " vs organized cloud " +
                     std::to_string(view.width) + "x" + std::to_string(view.height));
  }
  const Grid grid{view};
  cv::Mat img(image.height, image.width, CV_8U, const_cast<std::uint8_t*>(image.pixels.data()));
  cv::Mat mask(image.height, image.width, CV_8U);  // detect only where 3D exists
  for (int y = 0; y < image.height; ++y) {
    for (int x = 0; x < image.width; ++x) mask.at<std::uint8_t>(y, x) = grid.ok(x, y) ? 255 : 0;
  }
  std::vector<cv::KeyPoint> keypoints;
  cv::Mat descriptors;
  const Eigen::Vector2d scale = detect(img, mask, params, keypoints, descriptors);
  const ScalarField* unc = view.scalar(params.uncertainty_field);
  if (unc && unc->values.size() != view.size()) unc = nullptr;
  ViewFeatures out;
  out.type = params.type;
  out.detected = static_cast<int>(keypoints.size());
  std::vector<int> kept_rows;
  // OpenCV's SIFT detects on the image upsampled x2 (resize, pixel-centre convention: orig =
  // dbl / 2 - 0.25) but maps back with orig = dbl / 2, so its keypoints sit 0.25 px too far right
  // and down (the bias OpenCV 4.8's enable_precise_upscale removes, off by default). Undone here:
  // it moved the 3D pairs by ~0.1 mm each and the coarse pose by ~0.35 mm in the tests.
  const double shift = params.type == FeatureType::Sift ? 0.25 : 0.0;
  // Detected at a scale (pixel-centre convention): full = (small + 0.5) / scale - 0.5.
  for (size_t k = 0; k < keypoints.size(); ++k) {
    const double u = (keypoints[k].pt.x - shift + 0.5) / scale.x() - 0.5;
    const double v = (keypoints[k].pt.y - shift + 0.5) / scale.y() - 0.5;
    const auto lifted = lift(grid, u, v, params);
    if (!lifted) continue;
    const double loc =
        params.keypoint_sigma_px / scale.minCoeff() * grid.footprint(lifted->x, lifted->y);
    double depth = 0.0;
    if (unc) {
      const float s = unc->values[static_cast<size_t>(lifted->y) * view.width + lifted->x];
      if (std::isfinite(s)) depth = s;
    }
    out.uv.emplace_back(u, v);
    out.p_in_cloud.push_back(view.origin + lifted->p);
    out.sigma_mm.push_back(std::sqrt(loc * loc + depth * depth));
    kept_rows.push_back(static_cast<int>(k));
  }
  out.descriptors.create(static_cast<int>(kept_rows.size()), descriptors.cols, descriptors.type());
  for (size_t r = 0; r < kept_rows.size(); ++r) {
    descriptors.row(kept_rows[r]).copyTo(out.descriptors.row(static_cast<int>(r)));
  }
  return out;
}

ViewFeatures extract_features(const PointCloud& view, const FeatureParams& params) {
  return extract_features(texture_image(view, params.texture_field), view, params);
}

std::vector<FeatureMatch> match_features(const ViewFeatures& source, const ViewFeatures& target,
                                         const MatchParams& params) {
  std::vector<FeatureMatch> out;
  if (source.descriptors.rows == 0 || target.descriptors.rows < 2) return out;
  if (source.descriptors.type() != target.descriptors.type() ||
      source.descriptors.cols != target.descriptors.cols) {
    throw InputError("match_features: descriptor types differ (ORB vs SIFT?)");
  }
  const bool hamming = source.descriptors.type() == CV_8U;
  const NearestPairs nn = nearest_pairs(source.descriptors, target.descriptors, hamming);
  for (int i = 0; i < source.descriptors.rows; ++i) {
    const int j = nn.best[static_cast<size_t>(i)];
    if (j < 0 || nn.second[static_cast<size_t>(i)] < 0) continue;
    const float d = nn.best_d[static_cast<size_t>(i)];
    if (!(d < params.ratio * nn.second_d[static_cast<size_t>(i)])) continue;
    if (params.mutual && nn.backward[static_cast<size_t>(j)] != i) continue;
    out.push_back({i, j, d});
  }
  return out;
}

int orb_match_count(const ViewFeatures& a, const ViewFeatures& b, const MatchParams& params) {
  return static_cast<int>(match_features(a, b, params).size());
}

}  // namespace inspect3d::reg
