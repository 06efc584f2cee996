// Board corners and projector corners by local homographies (Moreno & Taubin 2012, sec. 3.2).
#include "inspect3d/sl/calibration_corners.hpp"

#include <algorithm>
#include <cmath>
#include <opencv2/calib3d.hpp>
#include <opencv2/imgproc.hpp>

#include "inspect3d/sl/calibration_charuco.hpp"

namespace inspect3d::sl {

ImageU8 to_u8_saturated(const ImageF& image, double scale) {
  ImageU8 out(image.width, image.height);
  for (size_t i = 0; i < image.pixels.size(); ++i) {
    const double v = std::round(image.pixels[i] * scale);
    out.pixels[i] = static_cast<std::uint8_t>(std::clamp(std::isfinite(v) ? v : 0.0, 0.0, 255.0));
  }
  return out;
}

BoardDetection detect_board(const ImageU8& image, const BoardSpec& board,
                            const CornerDetectParams& params) {
  if (board.type == BoardType::Charuco) return detect_charuco(image, board, params);
  BoardDetection det;
  if (image.empty() || board.cols < 2 || board.rows < 2) return det;
  // cv::Mat over our buffer without copying; OpenCV does not write to it.
  const cv::Mat img(image.height, image.width, CV_8UC1,
                    const_cast<std::uint8_t*>(image.pixels.data()));
  int flags = 0;
  if (params.adaptive_threshold) flags |= cv::CALIB_CB_ADAPTIVE_THRESH;
  if (params.normalize_image) flags |= cv::CALIB_CB_NORMALIZE_IMAGE;
  std::vector<cv::Point2f> corners;
  if (!cv::findChessboardCorners(img, cv::Size(board.cols, board.rows), corners, flags)) return det;
  if (params.subpix_half_window_px > 0) {
    const int n = params.subpix_half_window_px, z = params.subpix_zero_zone_px;
    cv::cornerSubPix(img, corners, cv::Size(n, n), cv::Size(z, z),
                     cv::TermCriteria(cv::TermCriteria::EPS + cv::TermCriteria::COUNT, 30, 0.01));
  }
  det.found = true;
  det.corners.reserve(corners.size());
  for (const auto& c : corners) det.corners.emplace_back(c.x, c.y);
  return det;
}

namespace {

struct WindowSamples {
  std::vector<cv::Point2d> camera;
  std::vector<cv::Point2d> projector;
};

// Valid decoded pixels in the (2n+1)^2 window centred on the corner's nearest pixel.
WindowSamples collect_window(const ProjectorMap& map, const Eigen::Vector2d& corner, int n) {
  WindowSamples s;
  const int cx = static_cast<int>(std::lround(corner.x()));
  const int cy = static_cast<int>(std::lround(corner.y()));
  const int y0 = std::max(cy - n, 0), y1 = std::min(cy + n, map.height - 1);
  const int x0 = std::max(cx - n, 0), x1 = std::min(cx + n, map.width - 1);
  for (int y = y0; y <= y1; ++y) {
    for (int x = x0; x <= x1; ++x) {
      if (!map.valid(x, y)) continue;
      const float up = map.up(x, y), vp = map.vp(x, y);
      if (!std::isfinite(up) || !std::isfinite(vp)) continue;
      s.camera.emplace_back(x, y);
      s.projector.emplace_back(up, vp);
    }
  }
  return s;
}

int cv_method(HomographyMethod m) {
  switch (m) {
    case HomographyMethod::LeastSquares:
      return 0;
    case HomographyMethod::Lmeds:
      return cv::LMEDS;
    case HomographyMethod::Ransac:
      return cv::RANSAC;
  }
  return 0;
}

std::optional<Eigen::Vector2d> map_corner(const WindowSamples& s, const Eigen::Vector2d& corner,
                                          const ProjectorCornerParams& p) {
  // Centre the camera coordinates on the corner: the homography is then evaluated at the origin,
  // and the fit is better conditioned (OpenCV normalizes too, this costs nothing).
  std::vector<cv::Point2d> cam(s.camera.size());
  for (size_t i = 0; i < cam.size(); ++i)
    cam[i] = s.camera[i] - cv::Point2d(corner.x(), corner.y());
  const cv::Mat H =
      cv::findHomography(cam, s.projector, cv_method(p.method), p.ransac_threshold_px);
  if (H.empty()) return std::nullopt;
  const double w = H.at<double>(2, 2);
  const Eigen::Vector2d q(H.at<double>(0, 2) / w, H.at<double>(1, 2) / w);
  if (!std::isfinite(q.x()) || !std::isfinite(q.y())) return std::nullopt;
  return q;
}

}  // namespace

std::vector<std::optional<Eigen::Vector2d>> projector_corners(
    const ProjectorMap& map, const std::vector<Eigen::Vector2d>& camera_corners,
    const ProjectorCornerParams& params) {
  std::vector<std::optional<Eigen::Vector2d>> out(camera_corners.size());
  if (!map.has_up || !map.has_vp || map.valid.empty()) return out;
  const size_t min_pixels = static_cast<size_t>(std::max(params.min_pixels, 4));
  for (size_t i = 0; i < camera_corners.size(); ++i) {
    const WindowSamples s = collect_window(map, camera_corners[i], params.half_window_px);
    if (s.camera.size() < min_pixels) continue;
    out[i] = map_corner(s, camera_corners[i], params);
  }
  return out;
}

}  // namespace inspect3d::sl
