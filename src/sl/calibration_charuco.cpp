// ChArUco detection and drawing with OpenCV 4.6's aruco module (see calibration_charuco.hpp).
#include "inspect3d/sl/calibration_charuco.hpp"

#include <algorithm>
#include <opencv2/aruco/charuco.hpp>
#include <opencv2/imgproc.hpp>
#include <set>

#include "calibration_board_internal.hpp"
#include "inspect3d/core/error.hpp"

namespace inspect3d::sl {

namespace {

static_assert(cv::aruco::DICT_APRILTAG_36h11 == 20, "dictionary table of calibration_board_spec");

cv::Ptr<cv::aruco::CharucoBoard> make_board(const BoardSpec& b) {
  validate_board(b, "charuco");
  const auto dict = cv::aruco::getPredefinedDictionary(detail::dictionary_index(b.dictionary));
  return cv::aruco::CharucoBoard::create(b.cols + 1, b.rows + 1, static_cast<float>(b.square_mm),
                                         static_cast<float>(b.marker_side_mm()), dict);
}

// True when the ids span >= 2 grid rows and >= 2 grid columns (not all on one line of the grid).
bool spans_grid(const std::vector<int>& ids, int cols) {
  std::set<int> xs, ys;
  for (int id : ids) xs.insert(id % cols), ys.insert(id / cols);
  return xs.size() >= 2 && ys.size() >= 2;
}

}  // namespace

BoardDetection detect_charuco(const ImageU8& image, const BoardSpec& board,
                              const CornerDetectParams& params) {
  const auto cv_board = make_board(board);
  BoardDetection det;
  if (image.empty()) {
    det.reason = "empty image";
    return det;
  }
  // cv::Mat over our buffer without copying; OpenCV does not write to it.
  const cv::Mat img(image.height, image.width, CV_8UC1,
                    const_cast<std::uint8_t*>(image.pixels.data()));
  std::vector<std::vector<cv::Point2f>> marker_corners;
  std::vector<int> marker_ids;
  cv::aruco::detectMarkers(img, cv_board->dictionary, marker_corners, marker_ids);
  det.markers = static_cast<int>(marker_ids.size());
  std::vector<cv::Point2f> corners;
  std::vector<int> ids;
  if (!marker_ids.empty())
    cv::aruco::interpolateCornersCharuco(marker_corners, marker_ids, img, cv_board, corners, ids,
                                         cv::noArray(), cv::noArray(), params.charuco_min_markers);
  const int min_corners = std::max(params.charuco_min_corners, 4);
  if (static_cast<int>(ids.size()) < min_corners || !spans_grid(ids, board.cols)) {
    det.reason = std::to_string(det.markers) + " " + board.dictionary + " markers, " +
                 std::to_string(ids.size()) + " corners (need >= " + std::to_string(min_corners) +
                 " spanning 2 rows and 2 columns)";
    return det;
  }
  if (params.charuco_subpix_half_window_px > 0) {
    const int n = params.charuco_subpix_half_window_px;
    cv::cornerSubPix(img, corners, cv::Size(n, n), cv::Size(-1, -1),
                     cv::TermCriteria(cv::TermCriteria::EPS + cv::TermCriteria::COUNT, 30, 0.01));
  }
  det.found = true;
  for (size_t i = 0; i < ids.size(); ++i) {
    det.corners.emplace_back(corners[i].x, corners[i].y);
    det.ids.push_back(ids[i]);
  }
  return det;
}

ImageU8 charuco_board_image(const BoardSpec& board, int px_per_square) {
  const auto cv_board = make_board(board);
  if (px_per_square < 8)
    throw InputError("charuco_board_image: px_per_square " + std::to_string(px_per_square) +
                     ", need >= 8");
  const cv::Size size((board.cols + 1) * px_per_square, (board.rows + 1) * px_per_square);
  cv::Mat img;
  cv_board->draw(size, img, 0, 1);
  ImageU8 out(img.cols, img.rows);
  for (int y = 0; y < img.rows; ++y)
    for (int x = 0; x < img.cols; ++x) out(x, y) = img.at<std::uint8_t>(y, x);
  return out;
}

}  // namespace inspect3d::sl
