// Sightings merged into part defects over views (part_defects.cpp, twin_placement.cpp) on
// hand-made views of a flat 4-fold symmetric part: each view measures a 0.2 mm grid on z = 0 with
// deviation 0 except in its flaws' discs, and is posed on a twin T (its places are T * true).
// The truth is known exactly, so a part defect must sit on its flaw and hold only its sightings.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "../../src/inspect/pipeline_internal.hpp"

namespace inspect3d::inspect {
namespace {

constexpr double kSpacing = 0.2;  // mm, grid of the hand-made views

Eigen::Isometry3d turn_deg(double deg) {
  return Eigen::Isometry3d(
      Eigen::AngleAxisd(deg * std::numbers::pi / 180, Eigen::Vector3d::UnitZ()));
}

reg::SymmetryGroup four_fold() {
  reg::SymmetryGroup g;
  for (double deg : {90.0, 180.0, 270.0}) g.motions.push_back(turn_deg(deg));
  g.description = "4-fold about (0, 0, 1)";
  return g;
}

struct Flaw {
  Eigen::Vector2d centre;  ///< true place on the part, mm
  double radius = 2.0;     ///< disc, mm
  double depth = -0.1;     ///< deviation inside the disc, mm
};

bool in_disc(const Flaw& f, double x, double y) {
  return (Eigen::Vector2d(x, y) - f.centre).norm() <= f.radius;
}

// A trusted view posed on twin `twin` that measured the part's grid within `half` mm of the
// axis, except within `blind_mm` of the points in `blind` (places it did not see), and sighted
// `seen` (each also measured: its disc carries its depth).
ViewInspection make_view(int index, const Eigen::Isometry3d& twin, const std::vector<Flaw>& seen,
                         const std::vector<Eigen::Vector2d>& blind = {}, double blind_mm = 3.0,
                         double half = 14.0) {
  ViewInspection v;
  v.index = index;
  v.alignment.result.status = reg::RegistrationStatus::Ok;
  v.alignment.modulo_symmetry = true;
  PointCloud& c = v.deviation_cloud;
  std::vector<float> dev;
  for (double x = -half; x <= half; x += kSpacing)
    for (double y = -half; y <= half; y += kSpacing) {
      bool hidden = false;
      for (const Eigen::Vector2d& b : blind)
        hidden = hidden || (Eigen::Vector2d(x, y) - b).norm() < blind_mm;
      if (hidden) continue;
      float d = 0.0f;
      for (const Flaw& f : seen)
        if (in_disc(f, x, y)) d = static_cast<float>(f.depth);
      c.positions.push_back((twin * Eigen::Vector3d(x, y, 0)).cast<float>());
      dev.push_back(d);
    }
  c.width = static_cast<int>(c.positions.size());
  c.add_scalar("deviation").values = dev;
  for (const Flaw& f : seen) {
    Defect d;
    d.kind = DefectKind::Dent;
    d.peak_deviation = {f.depth, 0.003};
    d.mean_deviation = {0.8 * f.depth, 0.001};
    DefectFootprint fp;
    for (double x = f.centre.x() - f.radius; x <= f.centre.x() + f.radius; x += kSpacing)
      for (double y = f.centre.y() - f.radius; y <= f.centre.y() + f.radius; y += kSpacing)
        if (in_disc(f, x, y)) {
          const Eigen::Vector3d p = twin * Eigen::Vector3d(x, y, -0.1);
          fp.points.push_back(p);
          fp.areas.push_back(static_cast<float>(kSpacing * kSpacing));
          d.bounds.extend(p);
        }
    d.centroid = twin * Eigen::Vector3d(f.centre.x(), f.centre.y(), -0.1);
    d.area_mm2 = std::numbers::pi * f.radius * f.radius;
    v.defects.push_back(d);
    v.footprints.push_back(fp);
  }
  return v;
}

InspectParams params() {
  InspectParams p;
  p.tolerance = ToleranceBand::symmetric(0.05);
  return p;
}

// The part defect whose centroid lies nearest to `true_place`, with its distance. View 0, posed
// on the identity, saw most flaws in every test, so it sets the frame: the part's own.
std::pair<const PartDefect*, double> nearest(const std::vector<PartDefect>& defects,
                                             const Eigen::Vector2d& true_place) {
  std::pair<const PartDefect*, double> best{nullptr, 1e9};
  const Eigen::Vector3d t(true_place.x(), true_place.y(), -0.1);
  for (const PartDefect& pd : defects)
    if ((pd.defect.centroid - t).norm() < best.second)
      best = {&pd, (pd.defect.centroid - t).norm()};
  return best;
}

// Seed 3 of the plain end cover in small: two dents at near-twin places (B is 1.5 mm from A's
// 180-degree twin) and a third, C, at no twin of them. A view posed on the 180-degree twin that
// did not see C's place lays A onto B and B onto A as well as onto themselves (2 sightings met
// either way); only C tells the twins apart: under the wrong one this view measured C's place
// clean. The old rule (most sightings met, ties to the first motion) mixed A with B.
TEST(PartDefectMerge, NearTwinFlawsAreEachTheirOwnPartDefect) {
  const Flaw a{{10.0, 0.0}}, b{{-10.0, 1.5}}, c{{0.0, 5.0}, 1.5};
  std::vector<ViewInspection> views = {make_view(0, Eigen::Isometry3d::Identity(), {a, b, c}),
                                       make_view(1, turn_deg(180), {a, b}, {c.centre})};
  const std::vector<PartDefect> out = detail::merge_part_defects(views, params(), four_fold());
  ASSERT_EQ(out.size(), 3u);
  for (const Flaw& f : {a, b}) {
    const auto [pd, distance] = nearest(out, f.centre);
    // Both views' footprints of the flaw are the same disc: the union's centroid is the disc's
    // centre to within the grid's 0.2 mm sampling of the disc edge (< 0.02 mm). A mix of A's
    // and B's sightings would sit 0.75 mm off.
    EXPECT_LT(distance, 0.05);
    EXPECT_EQ(pd->views, (std::vector<int>{0, 1}));
    // One disc of r = 2 mm: 12.6 mm^2; a union with the other flaw's disc would be ~18 mm^2.
    EXPECT_NEAR(pd->defect.area_mm2, std::numbers::pi * 4.0, 0.8);
  }
  EXPECT_EQ(nearest(out, c.centre).first->views, (std::vector<int>{0}));
}

// Two sightings of one view at different places (their grown boxes do not meet) are two flaws,
// even when another view's single, larger sighting overlaps both: that one joins the nearer.
TEST(PartDefectMerge, TwoPlacesOfOneViewAreNeverOnePartDefect) {
  const Flaw a{{10.0, 0.0}, 1.0}, b{{10.0, -3.4}, 1.0};  // boxes 1.4 mm apart, grown by 2 x 0.5
  const Flaw bridge{{10.0, -1.7}, 2.7};                  // one region over both places
  std::vector<ViewInspection> views = {make_view(0, Eigen::Isometry3d::Identity(), {a, b}),
                                       make_view(1, Eigen::Isometry3d::Identity(), {bridge})};
  for (ViewInspection& v : views) v.alignment.modulo_symmetry = false;  // absolute poses
  const std::vector<PartDefect> out = detail::merge_part_defects(views, params(), {});
  ASSERT_EQ(out.size(), 2u);
  int with_both_views = 0;
  for (const PartDefect& pd : out) {
    EXPECT_EQ(pd.views.front(), 0);
    with_both_views += pd.views.size() == 2;
  }
  EXPECT_EQ(with_both_views, 1);
}

// A view whose one sighting lands on a placed flaw under two twins, with nothing it measured to
// tell them apart, is not merged with either: the part then lists the flaw it saw once more
// (at a twin place) rather than risk making two flaws one.
TEST(PartDefectMerge, AViewThatFitsTwoTwinsEquallyIsMergedWithNeither) {
  const Flaw a{{10.0, 0.0}}, b{{0.0, 10.0}};  // b at a's 90-degree twin place
  // View 0 saw both and measured only around them; view 1, on the 90-degree twin, saw only a
  // and measured only around it, so both laying its sighting onto a and onto b fit.
  ViewInspection v0 = make_view(0, Eigen::Isometry3d::Identity(), {a, b}, {}, 0.0, 14.0);
  ViewInspection v1 = make_view(1, turn_deg(90), {a}, {}, 0.0, 14.0);
  auto keep_near = [](ViewInspection& v, const std::vector<Eigen::Vector3d>& places) {
    PointCloud& c = v.deviation_cloud;
    std::vector<Eigen::Vector3f> pos;
    std::vector<float> dev;
    for (size_t i = 0; i < c.size(); ++i)
      for (const Eigen::Vector3d& p : places)
        if ((c.positions[i].cast<double>() - p).norm() < 3.0) {
          pos.push_back(c.positions[i]);
          dev.push_back(c.scalar("deviation")->values[i]);
          break;
        }
    c.positions = pos;
    c.width = static_cast<int>(pos.size());
    c.scalar("deviation")->values = dev;
  };
  keep_near(v0, {{10, 0, 0}, {0, 10, 0}});
  keep_near(v1, {turn_deg(90) * Eigen::Vector3d(10, 0, 0)});
  std::vector<ViewInspection> views = {v0, v1};
  const std::vector<PartDefect> out = detail::merge_part_defects(views, params(), four_fold());
  ASSERT_EQ(out.size(), 3u);
  for (const PartDefect& pd : out) EXPECT_EQ(pd.views.size(), 1u);
}

// Where what a view measured tells the twins apart, its sighting is laid onto the flaw it is.
TEST(PartDefectMerge, AViewOnATwinIsLaidOntoTheFlawItSaw) {
  const Flaw a{{10.0, 0.0}}, b{{0.0, 10.0}};  // b at a's 90-degree twin place
  // View 1, on the 270-degree twin, saw a but not b's place, and measured the rest of the part
  // clean: laid onto b, a's place would be one it measured clean.
  std::vector<ViewInspection> views = {make_view(0, Eigen::Isometry3d::Identity(), {a, b}),
                                       make_view(1, turn_deg(270), {a}, {b.centre})};
  const std::vector<PartDefect> out = detail::merge_part_defects(views, params(), four_fold());
  ASSERT_EQ(out.size(), 2u);
  EXPECT_EQ(nearest(out, a.centre).first->views, (std::vector<int>{0, 1}));
  EXPECT_EQ(nearest(out, b.centre).first->views, (std::vector<int>{0}));
  EXPECT_LT(nearest(out, a.centre).second, 0.05);  // as in the first test
}

}  // namespace
}  // namespace inspect3d::inspect
