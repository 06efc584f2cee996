// reg::match_features (the per-view SIFT pairs and ORB retrieval of library alignment) against
// cv::BFMatcher, the brute force it replaced: one distance pass must give exactly BFMatcher's
// ratio-tested, mutual matches, ties included (issue 9, speed of one view). Lives here because
// the inspection's speed work changed it; the matcher itself is in src/register/features.cpp.
#include <gtest/gtest.h>

#include <opencv2/features2d.hpp>
#include <random>

#include "inspect3d/register/features.hpp"

namespace {

using namespace inspect3d;

// The pre-speed-work implementation, verbatim: knnMatch k = 2, ratio test, mutual by match().
std::vector<reg::FeatureMatch> brute_force(const reg::ViewFeatures& source,
                                           const reg::ViewFeatures& target,
                                           const reg::MatchParams& params) {
  std::vector<reg::FeatureMatch> out;
  if (source.descriptors.rows == 0 || target.descriptors.rows < 2) return out;
  const int norm = source.descriptors.type() == CV_8U ? cv::NORM_HAMMING : cv::NORM_L2;
  cv::BFMatcher matcher(norm);
  std::vector<std::vector<cv::DMatch>> forward;
  matcher.knnMatch(source.descriptors, target.descriptors, forward, 2);
  std::vector<cv::DMatch> backward;
  if (params.mutual) matcher.match(target.descriptors, source.descriptors, backward);
  for (const auto& m : forward) {
    if (m.size() < 2 || !(m[0].distance < params.ratio * m[1].distance)) continue;
    if (params.mutual && backward[static_cast<size_t>(m[0].trainIdx)].trainIdx != m[0].queryIdx)
      continue;
    out.push_back({m[0].queryIdx, m[0].trainIdx, m[0].distance});
  }
  return out;
}

// Descriptors with structure: `rows` noisy copies of `bases` prototypes, so true matches, near
// ties and (for 8-bit, exactly repeated rows) exact ties all occur.
reg::ViewFeatures features(int rows, int cols, int type, int bases, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_int_distribution<int> pick(0, bases - 1), byte(0, 255), flip(0, 9);
  std::normal_distribution<float> noise(0.0f, 8.0f);
  std::mt19937 proto_rng(7);  // the same prototypes for source and target
  std::vector<std::vector<int>> proto(static_cast<size_t>(bases), std::vector<int>(cols));
  for (auto& p : proto)
    for (int& v : p) v = std::uniform_int_distribution<int>(0, 255)(proto_rng);
  reg::ViewFeatures f;
  f.type = type == CV_8U ? reg::FeatureType::Orb : reg::FeatureType::Sift;
  f.descriptors.create(rows, cols, type);
  for (int r = 0; r < rows; ++r) {
    const std::vector<int>& p = proto[static_cast<size_t>(pick(rng))];
    for (int c = 0; c < cols; ++c) {
      if (type == CV_8U)
        f.descriptors.at<std::uint8_t>(r, c) =
            static_cast<std::uint8_t>(flip(rng) == 0 ? byte(rng) : p[static_cast<size_t>(c)]);
      else
        f.descriptors.at<float>(r, c) =
            std::max(0.0f, static_cast<float>(p[static_cast<size_t>(c)]) + noise(rng));
    }
  }
  if (rows > 4) f.descriptors.row(0).copyTo(f.descriptors.row(rows - 1));  // an exact duplicate
  f.uv.assign(static_cast<size_t>(rows), Eigen::Vector2d::Zero());
  f.p_in_cloud.assign(static_cast<size_t>(rows), Eigen::Vector3d::Zero());
  f.sigma_mm.assign(static_cast<size_t>(rows), 0.0);
  return f;
}

void expect_same(const std::vector<reg::FeatureMatch>& got,
                 const std::vector<reg::FeatureMatch>& want) {
  ASSERT_EQ(got.size(), want.size());
  for (size_t k = 0; k < got.size(); ++k) {
    EXPECT_EQ(got[k].source, want[k].source) << k;
    EXPECT_EQ(got[k].target, want[k].target) << k;
    EXPECT_EQ(got[k].distance, want[k].distance) << k;  // bitwise: the same distance function
  }
}

struct Case {
  int source_rows, target_rows, cols, type, bases;
};

TEST(FeatureMatching, EqualsBruteForceForSiftAndOrb) {
  // Sizes across the 256-row blocks (1, one block, several, a remainder) and both types: SIFT
  // (128 floats) and ORB (32 bytes, integer distances: many exact ties).
  const Case cases[] = {{1, 2, 128, CV_32F, 1},       {300, 2, 128, CV_32F, 3},
                        {700, 900, 128, CV_32F, 200}, {2000, 1500, 128, CV_32F, 600},
                        {257, 1000, 32, CV_8U, 40},   {1000, 1000, 32, CV_8U, 300},
                        {513, 3, 32, CV_8U, 2}};
  unsigned seed = 1;
  int nonempty = 0;
  for (const Case& c : cases) {
    const reg::ViewFeatures s = features(c.source_rows, c.cols, c.type, c.bases, seed++);
    const reg::ViewFeatures t = features(c.target_rows, c.cols, c.type, c.bases, seed++);
    for (const bool mutual : {true, false}) {
      for (const float ratio : {0.8f, 1.0f}) {
        SCOPED_TRACE(testing::Message() << c.source_rows << "x" << c.target_rows << " type "
                                        << c.type << " mutual " << mutual << " ratio " << ratio);
        reg::MatchParams mp;
        mp.mutual = mutual;
        mp.ratio = ratio;
        const auto want = brute_force(s, t, mp);
        nonempty += want.empty() ? 0 : 1;
        expect_same(reg::match_features(s, t, mp), want);
      }
    }
  }
  EXPECT_GT(nonempty, 20);  // the cases do produce matches to compare
}

TEST(FeatureMatching, TooFewTargetsGiveNoMatch) {
  const reg::ViewFeatures s = features(10, 128, CV_32F, 3, 1);
  const reg::ViewFeatures t = features(1, 128, CV_32F, 3, 2);
  EXPECT_TRUE(reg::match_features(s, t).empty());
  EXPECT_TRUE(brute_force(s, t, {}).empty());
}

}  // namespace
