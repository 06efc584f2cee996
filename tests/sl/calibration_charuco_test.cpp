// ChArUco building blocks: the board description's validation, and detection on an analytic
// warp of OpenCV's own board drawing (full and partial views) against the corners' true
// positions, which also checks that ChArUco ids are BoardSpec object-point indices.
#include "inspect3d/sl/calibration_charuco.hpp"

#include <gtest/gtest.h>

#include <functional>
#include <opencv2/imgproc.hpp>

#include "inspect3d/core/error.hpp"
#include "inspect3d/sl/calibration_capture.hpp"

namespace inspect3d::sl {
namespace {

BoardSpec charuco(int squares_x, int squares_y, double square_mm) {
  BoardSpec b{squares_x - 1, squares_y - 1, square_mm};
  b.type = BoardType::Charuco;
  return b;
}

// Runs f, expects an InputError whose message contains every one of `parts`.
void expect_error_naming(const std::function<void()>& f, const std::vector<std::string>& parts) {
  try {
    f();
    ADD_FAILURE() << "expected InputError";
  } catch (const InputError& e) {
    for (const auto& p : parts)
      EXPECT_NE(std::string(e.what()).find(p), std::string::npos) << e.what() << " lacks " << p;
  }
}

TEST(CharucoBoard, InvalidParametersNameTheField) {
  EXPECT_NO_THROW(validate_board(charuco(10, 8, 3.5), "test"));
  BoardSpec b = charuco(10, 8, 3.5);
  b.marker_mm = 3.5;  // = square: no white border left around the marker
  expect_error_naming([&] { validate_board(b, "test"); }, {"test", "board.marker_mm", "3.5"});
  b.marker_mm = -1.0;
  expect_error_naming([&] { validate_board(b, "test"); }, {"board.marker_mm", "-1"});
  b = charuco(10, 8, 3.5);
  b.dictionary = "DICT_5X5_99";
  expect_error_naming([&] { validate_board(b, "test"); }, {"board.dictionary", "DICT_5X5_99"});
  b = charuco(12, 10, 3.5);  // 60 markers
  b.dictionary = "DICT_4X4_50";
  expect_error_naming([&] { validate_board(b, "test"); }, {"board.dictionary", "50", "60"});
  b = charuco(10, 8, 0.0);
  expect_error_naming([&] { validate_board(b, "test"); }, {"board.square_mm"});
  // A checkerboard ignores the marker fields.
  BoardSpec checker{9, 7, 3.5};
  checker.marker_mm = 10.0, checker.dictionary = "nonsense";
  EXPECT_NO_THROW(validate_board(checker, "test"));
}

TEST(CharucoBoard, CalibrateCapturesChecksTheBoardBeforeLoading) {
  CaptureCalibrationParams p;
  p.solve.board = charuco(10, 8, 20.0);
  p.solve.board.marker_mm = 25.0;
  // The directory does not exist: the board error must come first (it is cheap to find).
  expect_error_naming([&] { (void)calibrate_captures({"/nonexistent/pose0"}, p); },
                      {"board.marker_mm", "25"});
}

// Board image (OpenCV's drawing) warped into a 640 x 480 camera by a homography; returns the
// image, and fills `truth` with every corner's true camera position (id = index).
ImageU8 warped_board(const BoardSpec& b, const Eigen::Matrix3d& cam_from_img,
                     std::vector<Eigen::Vector2d>& truth) {
  constexpr int kPx = 40;  // board image px per square
  const ImageU8 board = charuco_board_image(b, kPx);
  EXPECT_EQ(board.width, (b.cols + 1) * kPx);
  cv::Mat src(board.height, board.width, CV_8UC1, const_cast<std::uint8_t*>(board.pixels.data()));
  cv::Mat H(3, 3, CV_64F), dst;
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) H.at<double>(r, c) = cam_from_img(r, c);
  // Pixel centres at integers in both images: a square edge at board x = k * square lies at
  // board-image x = k * kPx - 0.5. White outside the board (a printed sheet's margin).
  cv::warpPerspective(src, dst, H, cv::Size(640, 480), cv::INTER_LINEAR, cv::BORDER_CONSTANT, 255);
  cv::GaussianBlur(dst, dst, cv::Size(0, 0), 0.7);  // lens blur; symmetric, keeps the corners
  truth.clear();
  for (const auto& p : b.object_points()) {
    const Eigen::Vector2d in_img =
        (p.head<2>() / b.square_mm + Eigen::Vector2d(1, 1)) * kPx - Eigen::Vector2d(0.5, 0.5);
    const Eigen::Vector3d q = cam_from_img * in_img.homogeneous();
    truth.push_back(q.head<2>() / q.z());
  }
  ImageU8 out(dst.cols, dst.rows);
  for (int y = 0; y < dst.rows; ++y)
    for (int x = 0; x < dst.cols; ++x) out(x, y) = dst.at<std::uint8_t>(y, x);
  return out;
}

// Worst corner error of a detection against the truth (by id), and ids seen.
double worst_error(const BoardDetection& d, const std::vector<Eigen::Vector2d>& truth) {
  double worst = 0.0;
  for (size_t i = 0; i < d.corners.size(); ++i)
    worst = std::max(worst, (d.corners[i] - truth[d.id(i)]).norm());
  return worst;
}

TEST(CharucoDetect, FullAndPartialViewsGiveTrueCornersWithTheirIds) {
  const BoardSpec b = charuco(10, 8, 3.5);  // 63 corners, 40 markers
  Eigen::Matrix3d H;  // ~1.2 camera px per board px, a perspective tilt, slight rotation
  H << 1.15, 0.08, 30.0, -0.05, 1.2, 40.0, 1.0e-4, 5.0e-5, 1.0;
  std::vector<Eigen::Vector2d> truth;
  const BoardDetection full = detect_charuco(warped_board(b, H, truth), b, CornerDetectParams{});
  ASSERT_TRUE(full.found) << full.reason;
  EXPECT_EQ(full.corners.size(), 63u);
  EXPECT_GE(full.markers, 40);
  // A wrong id is off by a square (~45 px), interpolateCornersCharuco alone by 0.75 px worst
  // here; with the cornerSubPix step the same pipeline in Python/OpenCV 4.6 gives 0.026 px mean,
  // 0.056 px worst. 0.1 px is below both failures and far below a real calibration's RMS.
  EXPECT_LT(worst_error(full, truth), 0.1);

  // The same board moved 230 px left: about half of it leaves the image.
  Eigen::Matrix3d shift = Eigen::Matrix3d::Identity();
  shift(0, 2) = -230.0;
  const BoardDetection part =
      detect_charuco(warped_board(b, shift * H, truth), b, CornerDetectParams{});
  ASSERT_TRUE(part.found) << part.reason;
  int inside = 0;  // corners at least a square from the left edge: their markers are visible
  for (const auto& t : truth) inside += t.x() > 60.0 ? 1 : 0;
  EXPECT_LT(part.corners.size(), 50u);
  EXPECT_GE(static_cast<int>(part.corners.size()), inside);
  EXPECT_LT(worst_error(part, truth), 0.1);
  for (size_t i = 0; i < part.corners.size(); ++i) EXPECT_GE(part.corners[i].x(), 0.0);
}

TEST(CharucoDetect, PlainCheckerboardHasNoMarkers) {
  const BoardSpec b = charuco(10, 8, 3.5);
  ImageU8 img(640, 480, 255);  // checkers of 40 px, no markers in the white squares
  for (int y = 40; y < 360; ++y)
    for (int x = 40; x < 440; ++x)
      if (((x - 40) / 40 + (y - 40) / 40) % 2 == 0) img(x, y) = 0;
  const BoardDetection d = detect_charuco(img, b, CornerDetectParams{});
  EXPECT_FALSE(d.found);
  EXPECT_EQ(d.markers, 0);
  EXPECT_NE(d.reason.find("0 DICT_5X5_100 markers"), std::string::npos) << d.reason;
}

}  // namespace
}  // namespace inspect3d::sl
