// Real data: the GSoC 2015 statue capture (shared/data/structured-light/statue, OpenCV's
// structured_light tutorial set; manifest in data/real/statue). OpenCV's own Gray-code decoder
// (GrayCodePattern::getProjPixel plus its white-black shadow mask) is the oracle: with the same
// thresholds (|I - I_inv| >= 5 for every bit, white - black > 40) our decode must accept the same
// pixels and give the same projector column and row.
#include <gtest/gtest.h>

#include <filesystem>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/structured_light.hpp>
#include <sstream>

#include "inspect3d/core/capture.hpp"
#include "inspect3d/sl/decode.hpp"

using namespace inspect3d;

TEST(RealGrayDecode, StatueMatchesOpenCVGrayCodeDecoder) {
  const std::filesystem::path dir =
      std::filesystem::path(INSPECT3D_SOURCE_DIR) / "data/real/statue";
  const std::filesystem::path images =
      std::filesystem::path(INSPECT3D_SHARED_DATA) / "structured-light/statue/statue_front_side";
  if (!std::filesystem::exists(dir / "manifest.json") || !std::filesystem::exists(images))
    GTEST_SKIP() << "statue data not available";
  const Capture cap = load_capture(dir);
  ASSERT_EQ(cap.manifest.sequence.family, "gray_code");
  sl::DecodeParams prm;
  prm.gray_min_diff_dn = 5.0;    // OpenCV whiteThreshold: reject |diff| < 5
  prm.min_modulation_dn = 40.5;  // OpenCV blackThreshold: keep white - black > 40 (integer DN)
  // The manifest's first camera is the files named cam1.
  const sl::ProjectorMap m = sl::decode(cap.frames[0], cap.manifest.sequence, prm);
  ASSERT_TRUE(m.status.empty()) << m.status;

  std::vector<cv::Mat> patterns;
  for (int i = 1; i <= 42; ++i)
    patterns.push_back(
        cv::imread((images / ("pattern_cam1_im" + std::to_string(i) + ".jpg")).string(),
                   cv::IMREAD_GRAYSCALE));
  const cv::Mat white =
      cv::imread((images / "pattern_cam1_im43.jpg").string(), cv::IMREAD_GRAYSCALE);
  const cv::Mat black =
      cv::imread((images / "pattern_cam1_im44.jpg").string(), cv::IMREAD_GRAYSCALE);
  ASSERT_EQ(white.cols, m.width);
  cv::structured_light::GrayCodePattern::Params gp;
  gp.width = 1280;
  gp.height = 800;
  const auto gc = cv::structured_light::GrayCodePattern::create(gp);
  size_t both = 0, only_ours = 0, only_cv = 0, differ = 0;
  std::ostringstream mismatches;
  for (int y = 0; y < m.height; y += 2)  // every other pixel: OpenCV's per-pixel call is slow
    for (int x = 0; x < m.width; x += 2) {
      cv::Point pp;
      const bool cv_ok = white.at<uchar>(y, x) - black.at<uchar>(y, x) > 40 &&
                         !gc->getProjPixel(patterns, x, y, pp);
      const bool ours = m.valid(x, y) != 0;
      if (cv_ok && ours) {
        ++both;
        differ += m.up(x, y) != static_cast<float>(pp.x) || m.vp(x, y) != static_cast<float>(pp.y);
      } else {
        only_ours += ours;
        only_cv += cv_ok;
        if (ours || cv_ok)
          mismatches << " (" << x << "," << y << ") ours=" << ours << " up=" << m.up(x, y)
                     << " vp=" << m.vp(x, y)
                     << " white-black=" << white.at<uchar>(y, x) - black.at<uchar>(y, x);
      }
    }
  // README: about 0.95 Mpx valid at full resolution, i.e. ~0.24 M in this quarter sample.
  EXPECT_GT(both, 200000u);
  EXPECT_EQ(differ, 0u);
  EXPECT_EQ(only_ours, 0u) << mismatches.str();
  EXPECT_EQ(only_cv, 0u) << mismatches.str();
}
