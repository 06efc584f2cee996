// fit_revolution_axis on rendered 640x480 views (45 um depth noise, PCA normals on the grid):
// the end cover's axis is found from its view alone, where the part was turned; shapes whose
// normals meet no line (a box, the bunny) and a plane give none.
#include "inspect3d/register/revolution_axis.hpp"

#include <gtest/gtest.h>

#include <filesystem>
#include <numbers>
#include <random>
#include <string>
#include <utility>

#include "inspect3d/cloud/normals.hpp"
#include "inspect3d/cloud/transform.hpp"
#include "inspect3d/core/error.hpp"
#include "inspect3d/core/rig.hpp"
#include "inspect3d/register/pairwise.hpp"
#include "inspect3d/sim/motion.hpp"
#include "inspect3d/sim/primitives.hpp"
#include "inspect3d/sim/scenes.hpp"
#include "inspect3d/sim/view.hpp"

namespace inspect3d::reg {
namespace {

constexpr double kDeg = std::numbers::pi / 180.0;

const Rig& rig() {
  static const Rig r = sim::binned_rig(default_rig(), 2);
  return r;
}

std::vector<Eigen::Isometry3d> poses(const sim::Scene& scene, int n, double coverage) {
  sim::HandTurnedParams hp;
  hp.views = n;
  hp.coverage = coverage;
  hp.part_centre = scene.merged_mesh().bounds().center().cast<double>();
  return sim::hand_turned_poses(hp);
}

PointCloud view_with_normals(const sim::Scene& scene, const Eigen::Isometry3d& world_from_part) {
  sim::ViewParams vp;
  vp.render.rays_per_pixel = 1;
  vp.render.seed = 7;
  PointCloud c = sim::render_view(sim::posed_scene(scene, world_from_part), rig(), vp);
  cloud::NormalParams np;
  np.viewpoint = rig().cameras.front().device.dev_from_world.inverse().translation();
  cloud::estimate_normals(c, np);
  return c;
}

double distance_to_line(const Eigen::Vector3d& x, const SymmetryAxis& line) {
  return line.direction.cross(x - line.point).norm();
}

TEST(RevolutionAxis, EndCoverViewsGiveThePartAxisWhereverItWasTurned) {
  // The cover is a solid of revolution about its z axis through (0, 0, 0) but for 4 bolt holes.
  const sim::Scene cover = sim::make_end_cover_scene({});
  for (const Eigen::Isometry3d& pose : poses(cover, 6, 0.6)) {
    const PointCloud c = view_with_normals(cover, pose);
    const RevolutionAxisFit fit = fit_revolution_axis(c);
    ASSERT_TRUE(fit.axis) << fit.reason;
    const Eigen::Vector3d dir = pose.linear() * Eigen::Vector3d::UnitZ();
    // What the axis is for: ICP started from poses turned about it must be within its reach
    // (first correspondence distance 2 mm). 2 deg and 0.3 mm put a start on the cover's 18 mm
    // rim within ~1 mm of the exact turn; measured 0.3-1.5 deg, 0.12-0.25 mm (bolt holes).
    EXPECT_LT(std::acos(std::min(1.0, std::abs(fit.axis->direction.dot(dir)))), 2.0 * kDeg);
    const SymmetryAxis truth{pose.translation(), dir};
    EXPECT_LT(distance_to_line(fit.axis->point, truth), 0.3);
    EXPECT_GT(fit.agreeing_fraction, 0.7);
  }
}

TEST(RevolutionAxis, ABoxAndAPlaneHaveNone) {
  sim::Scene box;
  box.meshes.push_back(
      {"box", sim::make_box(Eigen::Vector3d(30, 20, 12)), sim::material_by_name("matte_plaster")});
  Eigen::Isometry3d tilted = Eigen::Isometry3d::Identity();
  tilted.linear() = (Eigen::AngleAxisd(0.6, Eigen::Vector3d::UnitX()) *
                     Eigen::AngleAxisd(0.5, Eigen::Vector3d::UnitY()))
                        .toRotationMatrix();
  const RevolutionAxisFit b = fit_revolution_axis(view_with_normals(box, tilted));
  EXPECT_FALSE(b.axis) << "agreeing " << b.agreeing_fraction;
  sim::Scene plane;
  plane.meshes.push_back({"plane", sim::make_box(Eigen::Vector3d(60, 60, 0.5)),
                          sim::material_by_name("matte_plaster")});
  const RevolutionAxisFit p =
      fit_revolution_axis(view_with_normals(plane, Eigen::Isometry3d::Identity()));
  EXPECT_FALSE(p.axis);
  EXPECT_FALSE(p.reason.empty());
}

TEST(RevolutionAxis, TheBunnyHasNone) {
  const std::string path = std::string(INSPECT3D_SHARED_DATA) + "/meshes/stanford-bunny.obj";
  if (!std::filesystem::exists(path)) GTEST_SKIP() << "no " << path;
  sim::BunnyParams bp;
  bp.path = path;
  bp.size = 36.0;
  const sim::Scene bunny = sim::make_bunny_scene(bp);
  for (const Eigen::Isometry3d& pose : poses(bunny, 4, 0.8)) {
    const RevolutionAxisFit fit = fit_revolution_axis(view_with_normals(bunny, pose));
    EXPECT_FALSE(fit.axis) << "agreeing " << fit.agreeing_fraction;
  }
}

TEST(RevolutionAxis, ACylinderGivesItsAxisAndBadInputIsAnError) {
  sim::Scene cyl;
  cyl.meshes.push_back(
      {"cylinder", sim::make_cylinder(12.0, 15.0, 256), sim::material_by_name("matte_plaster")});
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
  pose.linear() = Eigen::AngleAxisd(0.5, Eigen::Vector3d::UnitX()).toRotationMatrix();
  const RevolutionAxisFit fit = fit_revolution_axis(view_with_normals(cyl, pose));
  ASSERT_TRUE(fit.axis) << fit.reason;
  const Eigen::Vector3d dir = pose.linear() * Eigen::Vector3d::UnitZ();
  EXPECT_LT(std::acos(std::min(1.0, std::abs(fit.axis->direction.dot(dir)))), 0.5 * kDeg);
  EXPECT_LT(distance_to_line(fit.axis->point, {Eigen::Vector3d::Zero(), dir}), 0.1);

  PointCloud no_normals;  // unorganized: the fit needs its normals
  no_normals.positions.assign(100, Eigen::Vector3f::Zero());
  no_normals.width = 100;
  EXPECT_THROW((void)fit_revolution_axis(no_normals), InputError);
  RevolutionAxisParams bad;
  bad.agree_angle_rad = 0;
  EXPECT_THROW((void)fit_revolution_axis(view_with_normals(cyl, pose), bad), InputError);
}

// Registers view k onto view k + 1 for each k in `pairs`, the source thrown to a random rotation
// and a +-50 mm offset as in experiment registration; a trusted pose must be right. Returns how
// many target views had their axis estimated.
int expect_right_or_untrusted(const sim::Scene& part,
                              const std::vector<Eigen::Isometry3d>& world_from_part,
                              const std::vector<size_t>& pairs) {
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  int estimated = 0;
  for (size_t k : pairs) {
    View source{"source", view_with_normals(part, world_from_part[k]), {}, {}};
    View target{"target", view_with_normals(part, world_from_part[k + 1]), {}, {}};
    Eigen::Isometry3d throw_away = Eigen::Isometry3d::Identity();
    throw_away.linear() = Eigen::AngleAxisd(std::numbers::pi * u(rng),
                                            Eigen::Vector3d(u(rng), u(rng), u(rng)).normalized())
                              .toRotationMatrix();
    throw_away.translation() = 50.0 * Eigen::Vector3d(u(rng), u(rng), u(rng));
    for (size_t i = 0; i < source.cloud.size(); ++i) {
      source.cloud.positions[i] =
          (throw_away * source.cloud.positions[i].cast<double>()).cast<float>();
      source.cloud.normals[i] =
          (throw_away.linear() * source.cloud.normals[i].cast<double>()).cast<float>();
    }
    const Eigen::Isometry3d truth =
        world_from_part[k + 1] * world_from_part[k].inverse() * throw_away.inverse();
    PairwiseParams p;
    p.coarse = CoarseMethod::Geometry;
    const PairwiseResult r = register_views(source, target, p);
    estimated += r.estimated_target_axis.has_value();
    if (!r.result.trustworthy()) continue;
    const Eigen::Isometry3d e = r.result.target_from_source * truth.inverse();
    const Eigen::Vector3d c = truth * cloud::centroid(source.cloud);  // target frame
    // The registration experiment's success bound: 0.05 deg, 20 um.
    EXPECT_LT(Eigen::AngleAxisd(e.linear()).angle(), 0.05 * kDeg) << "view pair " << k;
    EXPECT_LT((e * c - c).norm(), 0.02) << "view pair " << k;
  }
  return estimated;
}

// Between two views of the plain end cover (4-fold, nearly a solid of revolution) geometry alone
// often cannot tell the pose: the result must then be untrusted, never a trusted twin or slide.
TEST(RevolutionAxis, PlainEndCoverBetweenTwoViewsIsRightOrNotTrusted) {
  const sim::Scene cover = sim::make_end_cover_scene({});
  EXPECT_GT(expect_right_or_untrusted(cover, poses(cover, 4, 0.5), {0, 1, 2}), 0)
      << "the axis of the target view was never estimated";
}

// Side and top views of the cover (the 48-view all-around sequence of `simulate --motion
// hand-turned`). Its rim shows no feature, and a pose turned about the axis can move the part of
// the source that the target never saw into the target's coverage: scored by the share of the
// source on the target's surface, such turns won (0.997 against 0.966 for the right pose) and
// were trusted, 28-34 deg wrong, for pairs 22, 25 and 26 as the CLI renders them. Here pair 44,
// a top view, was trusted 90 deg wrong: the four best starts all fell into that pose's basin, so
// the right pose was never refined to compete. (Pair 45 is trusted 90 deg wrong, about the part
// axis: a twin under the cover's exact 4-fold symmetry, which geometry alone cannot tell from the
// truth. Its twin fits better than the truth does (ICP fitness 0.90 against 0.60 from the true
// pose: the part turned so that the two views see the same sector's twins), so no start about
// the axis can refute it; experiment registration scores such twins separately.)
TEST(RevolutionAxis, PlainEndCoverSideViewsTurnedOutOfCoverageAreNotTrusted) {
  const sim::Scene cover = sim::make_end_cover_scene({});
  EXPECT_GT(expect_right_or_untrusted(cover, poses(cover, 48, 1.0), {22, 25, 26, 44}), 0);
}

// The score pair "(a vs b of the points on the surface" of a near-axis reason.
std::pair<double, double> near_axis_scores(const std::string& reason) {
  const size_t at = reason.find("after ICP (");
  if (at == std::string::npos) return {-1.0, -1.0};
  size_t used = 0;
  const double a = std::stod(reason.substr(at + 11), &used);
  const size_t vs = reason.find(" vs ", at);
  return {a, std::stod(reason.substr(vs + 4))};
}

// The same source points given relative to another origin (PointCloud::origin, as
// cloud::transformed leaves them after moving a view) must register the same way. The near-axis
// check once scored the source's positions without their origin: every pose then scored 0, so
// every such pair was called ambiguous whatever the evidence (experiment registration's plain end
// cover: 18 right poses, reasons "0.000000 vs 0.000000 of the points on the surface").
TEST(RevolutionAxis, ASourceWithAnOriginRegistersAsWithout) {
  const sim::Scene cover = sim::make_end_cover_scene({});
  const std::vector<Eigen::Isometry3d> world_from_part = poses(cover, 48, 1.0);
  const size_t k = 10;  // a side view whose rival poses score 0.92 against 0.94
  View source{"source", view_with_normals(cover, world_from_part[k]), {}, {}};
  View target{"target", view_with_normals(cover, world_from_part[k + 1]), {}, {}};
  View shifted = source;
  shifted.cloud.origin = Eigen::Vector3d(37.0, -21.0, 12.5);
  for (auto& x : shifted.cloud.positions)
    x = (x.cast<double>() - shifted.cloud.origin).cast<float>();
  PairwiseParams p;
  p.coarse = CoarseMethod::Geometry;
  View t1 = target, t2 = target;
  const PairwiseResult a = register_views(source, t1, p);
  const PairwiseResult b = register_views(shifted, t2, p);
  EXPECT_EQ(to_string(a.result.status), to_string(b.result.status))
      << a.result.reason << " | " << b.result.reason;
  const auto [a_rival, a_best] = near_axis_scores(a.result.reason);
  const auto [b_rival, b_best] = near_axis_scores(b.result.reason);
  ASSERT_GT(a_best, 0.5) << "the near-axis check did not decide this pair: " << a.result.reason;
  // ~5000 scored points re-expressed in float about another origin: a few may cross the
  // tolerance, 0.01 is 50 of them; the defect gave 0 against 0.94.
  EXPECT_NEAR(b_best, a_best, 0.01) << b.result.reason;
  EXPECT_NEAR(b_rival, a_rival, 0.01) << b.result.reason;
  // Float positions re-expressed about another origin move by ~1e-6 mm: the poses agree far
  // inside the success bound, while another basin would be degrees off.
  const Eigen::Isometry3d d = a.result.target_from_source * b.result.target_from_source.inverse();
  EXPECT_LT(Eigen::AngleAxisd(d.linear()).angle(), 1e-3 * kDeg);
}

}  // namespace
}  // namespace inspect3d::reg
