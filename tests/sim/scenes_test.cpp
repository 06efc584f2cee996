// Named scenes: analytic facts (bump caps, step heights, relief, holes) and the field of view.
#include "inspect3d/sim/scenes.hpp"

#include <gtest/gtest.h>

#include <filesystem>
#include <nlohmann/json.hpp>

#include "inspect3d/core/data_dir.hpp"
#include "inspect3d/core/error.hpp"
#include "inspect3d/core/rig.hpp"
#include "scenes_test_util.hpp"

namespace inspect3d::sim {
namespace {

using nlohmann::json;
using testing::top_hit;
namespace fs = std::filesystem;

const MeshObject& mesh_named(const Scene& s, const std::string& name) {
  for (const auto& m : s.meshes)
    if (m.name == name) return m;
  throw std::runtime_error("no mesh " + name);
}

TEST(BgaScene, SeventyTwoBumpCapsHaveExactlyTheRequestedHeight) {
  const Scene s = make_bga_scene({});
  ASSERT_EQ(s.spheres.size(), 72u);
  const double board_top = mesh_named(s, "board").mesh.bounds().max().z();
  EXPECT_EQ(board_top, 0.0);
  for (const auto& b : s.spheres)  // analytic: cap height = sphere top - board top
    EXPECT_NEAR(b.centre.z() + b.radius - board_top, 0.4, 1e-12);
  const json truth = json::parse(s.truth_json);
  ASSERT_EQ(truth["bumps"].size(), 72u);
  EXPECT_EQ(truth["bump_heights_mm"].size(), 72u);
}

TEST(BgaScene, PerBumpHeightsAndPositionsAreRespected) {
  BgaParams p;
  for (int i = 0; i < 72; ++i) p.bump_heights.push_back(0.2 + 0.005 * i);
  p.bump_heights[7] = 0.0;  // missing ball
  const Scene s = make_bga_scene(p);
  ASSERT_EQ(s.spheres.size(), 71u);
  const json truth = json::parse(s.truth_json);
  size_t k = 0;
  for (int i = 0; i < 72; ++i) {
    const json& t = truth["bumps"][i];
    EXPECT_EQ(t["height_mm"].get<double>(), p.bump_heights[i]);
    EXPECT_EQ(t["present"].get<bool>(), i != 7);
    if (i == 7) continue;
    const SphereObject& b = s.spheres[k++];
    EXPECT_EQ(b.name, "bump" + std::to_string(i));
    EXPECT_NEAR(b.centre.z() + b.radius, p.bump_heights[i], 1e-12);
    EXPECT_NEAR(b.centre.x(), t["centre_xy"][0].get<double>(), 1e-12);
    EXPECT_NEAR(b.centre.y(), t["centre_xy"][1].get<double>(), 1e-12);
    // Row-major, 1 mm pitch, grid centred: bump i is at column i % 9, row i / 9.
    EXPECT_NEAR(b.centre.x(), (i % 9 - 4.0) * 1.0, 1e-12);
    EXPECT_NEAR(b.centre.y(), (i / 9 - 3.5) * 1.0, 1e-12);
  }
}

TEST(BgaScene, WrongHeightCountIsAnInputError) {
  BgaParams p;
  p.bump_heights = {0.4, 0.4};
  try {
    (void)make_bga_scene(p);
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("bga.bump_heights"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("72"), std::string::npos) << e.what();
  }
  p.bump_heights.assign(72, 0.7);  // > 2 r = 0.6: no sphere gives such a cap
  EXPECT_THROW((void)make_bga_scene(p), InputError);
}

TEST(GaugeBlockScene, StepHeightsAreExactAndTopsFlat) {
  GaugeBlockParams p;
  p.step_heights = {0.5, 1.25, 3.0};
  const Scene s = make_gauge_block_scene(p);
  EXPECT_EQ(mesh_named(s, "base").mesh.bounds().max().z(), 0.0f);
  const json truth = json::parse(s.truth_json);
  for (int i = 0; i < 3; ++i) {
    const TriangleMesh& block = mesh_named(s, "block" + std::to_string(i)).mesh;
    const json& step = truth["steps"][i];
    EXPECT_NEAR(block.bounds().max().z(), p.step_heights[i], 1e-6);
    // Vertical line through the block centre hits its flat top at the step height.
    const double x = step["centre_xy"][0].get<double>();
    const auto hit = top_hit(block, x, 0.0);
    ASSERT_TRUE(hit);
    EXPECT_NEAR(hit->z, p.step_heights[i], 1e-6);
    EXPECT_TRUE(hit->faces_up);
    // Just inside the chamfer the top is still flat; just outside it has dropped.
    const double half_top = 0.5 * step["top_size_xy"][0].get<double>();
    EXPECT_NEAR(top_hit(block, x + half_top - 0.01, 0.0)->z, p.step_heights[i], 1e-6);
    EXPECT_LT(top_hit(block, x + half_top + 0.1, 0.0)->z, p.step_heights[i] - 0.05);
  }
}

TEST(CoinScene, ReliefRisesOnlyOnItsFeatures) {
  const Scene s = make_coin_scene({});
  const TriangleMesh& coin = s.meshes.at(0).mesh;
  EXPECT_NEAR(coin.bounds().max().z(), 0.15, 1e-6);
  EXPECT_NEAR(coin.bounds().min().z(), -2.0, 1e-6);
  auto z_at = [&](double x, double y) { return top_hit(coin, x, y)->z; };
  EXPECT_NEAR(z_at(0.0, 1.5), 0.15, 1e-6);   // star centre
  EXPECT_NEAR(z_at(0.0, 11.4), 0.15, 1e-6);  // rim ring
  EXPECT_NEAR(z_at(0.0, -4.2), 0.0, 1e-6);   // field between star and letters
  EXPECT_NEAR(z_at(12.2, 0.0), 0.0, 1e-6);   // field outside the ring
  // 'I' is the first letter: its top bar spans cells 1..3 of the first row below y = -6.
  const json truth = json::parse(s.truth_json);
  const json& text = truth["features"][2];
  const double x0 = text["top_left_xy"][0].get<double>(), cell = text["cell_mm"].get<double>();
  EXPECT_NEAR(z_at(x0 + 2.5 * cell, -6.0 - 0.5 * cell), 0.15, 1e-6);
  EXPECT_NEAR(z_at(x0 + 0.5 * cell, -6.0 - 3.5 * cell), 0.0, 1e-6);  // empty cell, flank away
}

TEST(EndCoverScene, HolesAreOpenAndFacesAtTheirHeights) {
  const Scene s = make_end_cover_scene({});
  const TriangleMesh& m = s.meshes.at(0).mesh;
  const json truth = json::parse(s.truth_json);
  EXPECT_FALSE(top_hit(m, 0.0, 0.0));  // through bore
  EXPECT_FALSE(top_hit(m, 20.0, 0.0));
  ASSERT_EQ(truth["holes"].size(), 4u);
  for (const auto& h : truth["holes"]) {
    const double x = h["centre_xy"][0].get<double>(), y = h["centre_xy"][1].get<double>();
    EXPECT_FALSE(top_hit(m, x, y)) << "hole at " << x << ", " << y << " is covered";
    EXPECT_FALSE(top_hit(m, x + 1.6, y));  // inside the Ø3.4 hole
    // On the 45 deg countersink; the hole is a polygon with ~2 deg steps (sagitta 3e-4 mm).
    EXPECT_NEAR(top_hit(m, x + 1.85, y)->z, -0.15, 1e-3);
    EXPECT_NEAR(top_hit(m, x + 2.2, y)->z, 0.0, 1e-6);  // face around it
  }
  EXPECT_NEAR(top_hit(m, 5.0, 0.0)->z, 3.0, 1e-6);    // boss top
  EXPECT_NEAR(top_hit(m, 17.6, 0.0)->z, -0.4, 1e-4);  // rim chamfer (chord of a 512-gon)
  // No cracks between the pieces: every line through the face region meets an upward face at
  // z = 0 (a golden-angle spiral of 1500 probes over the annulus 8.05..17.15 mm).
  int probes = 0;
  for (int i = 0; i < 1500; ++i) {
    const double r = std::sqrt(8.05 * 8.05 + (17.15 * 17.15 - 8.05 * 8.05) * (i + 0.5) / 1500);
    const double a = 2.39996322972865332 * i;
    const double x = r * std::cos(a), y = r * std::sin(a);
    bool near_hole = false;
    for (const auto& h : truth["holes"])
      near_hole |= std::hypot(x - h["centre_xy"][0].get<double>(),
                              y - h["centre_xy"][1].get<double>()) < 2.05;
    if (near_hole) continue;
    const auto hit = top_hit(m, x, y);
    ASSERT_TRUE(hit) << "crack at " << x << ", " << y;
    EXPECT_NEAR(hit->z, 0.0, 1e-6);
    EXPECT_TRUE(hit->faces_up);
    ++probes;
  }
  EXPECT_GT(probes, 1000);
}

TEST(NamedScenes, EveryNameBuildsAndFitsTheDefaultCameraView) {
  const bool have_bunny = fs::exists(fs::path(INSPECT3D_SHARED_DATA) / "meshes/stanford-bunny.obj");
  const PosedDevice cam = default_rig().cameras.at(0).device;
  for (const std::string& name : scene_names()) {
    if (name == "bunny" && !have_bunny) continue;
    // The bunny comes from the data folder named by INSPECT3D_DATA (never found by itself).
    if (name == "bunny") ::setenv(kDataDirEnv, INSPECT3D_SHARED_DATA, 1);
    const Scene s = build_scene(name);
    EXPECT_EQ(s.name, name);
    EXPECT_FALSE(s.meshes.empty() && s.spheres.empty()) << name;
    EXPECT_TRUE(json::parse(s.truth_json).is_object()) << name;
    if (name == "sphere_d150") continue;  // deliberately larger than the field
    const TriangleMesh all = s.merged_mesh(2);
    const Eigen::AlignedBox3f b = all.bounds();
    EXPECT_LE(std::max(-b.min().x(), b.max().x()), 26.0f) << name;
    EXPECT_LE(std::max(-b.min().y(), b.max().y()), 19.5f) << name;
    int outside = 0;  // the camera must see every vertex (the rig is tilted 13.5 deg)
    for (const auto& v : all.vertices) {
      const auto uv = cam.project_world(v.cast<double>());
      outside += !uv || uv->x() < 0 || uv->y() < 0 || uv->x() > 1279 || uv->y() > 959;
    }
    EXPECT_EQ(outside, 0) << name;
  }
}

TEST(NamedScenes, SphereD150HasItsApexAtTheOrigin) {
  const Scene s = build_scene("sphere_d150");
  ASSERT_EQ(s.spheres.size(), 1u);
  EXPECT_EQ(s.spheres[0].radius, 75.0);
  EXPECT_EQ(s.spheres[0].centre.z() + s.spheres[0].radius, 0.0);
}

TEST(NamedScenes, UnknownNameListsTheKnownOnes) {
  try {
    (void)build_scene("teapot");
    FAIL();
  } catch (const InputError& e) {
    const std::string msg = e.what();
    EXPECT_NE(msg.find("teapot"), std::string::npos) << msg;
    for (const auto& n : scene_names()) EXPECT_NE(msg.find(n), std::string::npos) << msg;
  }
}

}  // namespace
}  // namespace inspect3d::sim
