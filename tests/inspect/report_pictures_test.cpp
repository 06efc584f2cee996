// The report's pictures show the fixture's known deviations where they are: the bump red on the
// top, the dent blue on the front, the unmeasured strip grey underneath, defects circled only
// where they can be seen; for a mesh reference (Embree) and a cloud reference (splats) alike.
#include <gtest/gtest.h>

#include "inspect/report_fixture.hpp"
#include "inspect3d/inspect/report.hpp"

namespace inspect3d::inspect {
namespace {
using namespace report_fixture;

constexpr int kSize = 240;  // 1.05 x 26.9 mm half width: ~0.24 mm per pixel
constexpr int kTop = 4, kFront = 0, kBottom = 5;

bool contains(const std::vector<int>& v, int x) {
  return std::find(v.begin(), v.end(), x) != v.end();
}

Rgb pixel_at(const DeviationPainter& painter, const Picture& pic, int view,
             const Eigen::Vector3d& p) {
  const Eigen::Vector2d uv = painter.overview_view(view).project(p, pic.width);
  return pic.at(int(std::lround(uv.x())), int(std::lround(uv.y())));
}

void check_overviews(const Synthetic& s) {
  const ColourMap colours = make_colour_map(s.params, {});
  const DeviationPainter painter(s.result, s.reference, s.params, colours);
  const std::vector<Picture> pics = painter.overviews(6, kSize);
  ASSERT_EQ(pics.size(), 6u);
  // Faces seen head-on are lit fully (Lambert factor 1), so their colours are the map's own.
  // Probe points lie >= 1 mm (4 pixels) inside their regions and away from the marker rings'
  // ~3-5 mm radius... except the bump and dent centres, which the ring surrounds but not covers.
  EXPECT_EQ(pixel_at(painter, pics[kTop], kTop, kBumpCentre), ColourMap::kAboveEnd);
  EXPECT_EQ(pixel_at(painter, pics[kTop], kTop, {-12, -5, 10}), ColourMap::kInside);
  EXPECT_EQ(pixel_at(painter, pics[kFront], kFront, kDentCentre), ColourMap::kBelowEnd);
  EXPECT_EQ(pixel_at(painter, pics[kBottom], kBottom, {18, 0, -10}), ColourMap::kNoDeviation);
  EXPECT_EQ(pixel_at(painter, pics[kBottom], kBottom, {-10, 0, -10}), ColourMap::kInside);
  EXPECT_EQ(pics[kTop].at(0, 0), (Rgb{255, 255, 255}));  // background
  EXPECT_TRUE(contains(pics[kTop].marked_defects, 1));
  EXPECT_FALSE(contains(pics[kTop].marked_defects, 2));  // the dent faces -y
  EXPECT_TRUE(contains(pics[kFront].marked_defects, 2));
  // Splatted measured points show the 0.3 mm bump standing out of the top edge's silhouette in
  // the front view (correctly circled); the nominal mesh hides it there.
  if (s.reference.mesh) {
    EXPECT_FALSE(contains(pics[kFront].marked_defects, 1));
  }
  EXPECT_TRUE(pics[kBottom].marked_defects.empty());
  for (const PartDefect& pd : s.result.defects) {
    const Picture close = painter.closeup(pd, 120);
    // The close-up is centred on the centroid: the defect's plateau colour fills the middle.
    const Rgb expected = pd.defect.id == 1 ? ColourMap::kAboveEnd : ColourMap::kBelowEnd;
    EXPECT_EQ(close.at(60, 60), expected) << "defect " << pd.defect.id;
    EXPECT_EQ(close.at(59, 59), expected) << "defect " << pd.defect.id;
    size_t ring = 0;
    for (const Rgb& c : close.pixels) ring += c == Rgb{230, 0, 230};
    EXPECT_GT(ring, 100u) << "the outline is drawn";
  }
}

TEST(ReportPictures, MeshReferenceShowsKnownDeviations) {
  const Synthetic s = make_synthetic(0.25, true);
  check_overviews(s);
}

TEST(ReportPictures, CloudReferenceSplatsShowKnownDeviations) {
  const Synthetic s = make_synthetic(0.25, false);
  check_overviews(s);
}

TEST(ReportPictures, PointSpacingIsTheGridSpacing) {
  const Synthetic s = make_synthetic(0.5, true);
  const DeviationPainter painter(s.result, s.reference, s.params, make_colour_map(s.params, {}));
  // Grid steps are 2 half / floor(2 half / 0.5) = 0.5 mm exactly on every face.
  EXPECT_NEAR(painter.point_spacing_mm(), 0.5, 1e-5);
}

TEST(ReportPng, EncodesAndBase64MatchesKnownVectors) {
  // RFC 4648, Sec. 10 test vectors.
  auto b64 = [](const std::string& s) { return base64({s.begin(), s.end()}); };
  EXPECT_EQ(b64(""), "");
  EXPECT_EQ(b64("f"), "Zg==");
  EXPECT_EQ(b64("fo"), "Zm8=");
  EXPECT_EQ(b64("foo"), "Zm9v");
  EXPECT_EQ(b64("foobar"), "Zm9vYmFy");
  Picture pic;
  pic.width = 3;
  pic.height = 2;
  pic.pixels.assign(6, Rgb{1, 2, 3});
  const std::vector<std::uint8_t> png = encode_png(pic);
  ASSERT_GT(png.size(), 8u);
  EXPECT_EQ(std::string(png.begin() + 1, png.begin() + 4), "PNG");
  EXPECT_EQ(png_data_url(pic).rfind("data:image/png;base64,iVBORw0KGgo", 0), 0u);
}

}  // namespace
}  // namespace inspect3d::inspect
