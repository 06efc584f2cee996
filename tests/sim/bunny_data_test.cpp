// The bunny scene reads its mesh from the shared data folder named by INSPECT3D_DATA, and only
// from there: a ../shared/data that happens to lie above the working directory is never used, so
// these tests give the same answer wherever they run and whatever lies around them.
#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>

#include "inspect3d/core/data_dir.hpp"
#include "inspect3d/core/error.hpp"
#include "inspect3d/sim/scenes.hpp"

namespace inspect3d::sim {
namespace {

namespace fs = std::filesystem;

// Sets (or, with nullptr, clears) INSPECT3D_DATA and the working directory for one test.
class DataFolderScope {
 public:
  DataFolderScope(const char* data_dir, const fs::path& work_dir) : cwd_(fs::current_path()) {
    if (const char* v = std::getenv(kDataDirEnv)) saved_ = v, had_ = true;
    if (data_dir)
      ::setenv(kDataDirEnv, data_dir, 1);
    else
      ::unsetenv(kDataDirEnv);
    fs::current_path(work_dir);
  }
  ~DataFolderScope() {
    fs::current_path(cwd_);
    if (had_)
      ::setenv(kDataDirEnv, saved_.c_str(), 1);
    else
      ::unsetenv(kDataDirEnv);
  }
  DataFolderScope(const DataFolderScope&) = delete;
  DataFolderScope& operator=(const DataFolderScope&) = delete;

 private:
  fs::path cwd_;
  std::string saved_;
  bool had_ = false;
};

// outer/work is the working directory; outer/shared/data/meshes/stanford-bunny.obj holds a
// one-triangle stand-in, exactly where the old implicit lookup (../shared/data) would find it.
fs::path make_layout(const std::string& name) {
  const fs::path outer =
      fs::temp_directory_path() / ("inspect3d_bunny_" + name + "_" + std::to_string(::getpid()));
  fs::remove_all(outer);
  fs::create_directories(outer / "work");
  fs::create_directories(outer / "shared/data/meshes");
  std::ofstream(outer / "shared/data/meshes/stanford-bunny.obj") << "v 0 0 0\nv 1 0 0\nv 0 2 0\n"
                                                                    "f 1 2 3\n";
  return outer;
}

std::string message_of(const std::function<void()>& f) {
  try {
    f();
  } catch (const InputError& e) {
    return e.what();
  }
  return "(no InputError)";
}

TEST(BunnyData, WithoutADataFolderTheMessageSaysHowToSetOne) {
  const fs::path outer = make_layout("unset");
  {
    const DataFolderScope scope(nullptr, outer / "work");
    const std::string msg = message_of([] { (void)build_scene("bunny"); });
    EXPECT_NE(msg.find("stanford-bunny.obj"), std::string::npos) << msg;
    EXPECT_NE(msg.find(kDataDirEnv), std::string::npos) << msg;
  }
  fs::remove_all(outer);
}

TEST(BunnyData, AFolderThatLacksTheMeshIsNamedWithTheFile) {
  const fs::path outer = make_layout("empty");
  fs::create_directories(outer / "empty");
  {
    const DataFolderScope scope((outer / "empty").c_str(), outer / "work");
    const std::string msg = message_of([] { (void)build_scene("bunny"); });
    EXPECT_NE(msg.find((outer / "empty/meshes/stanford-bunny.obj").string()), std::string::npos)
        << msg;
    EXPECT_NE(msg.find("not found"), std::string::npos) << msg;
  }
  fs::remove_all(outer);
}

TEST(BunnyData, TheNamedFolderIsUsed) {
  const fs::path outer = make_layout("set");
  {
    const DataFolderScope scope((outer / "shared/data").c_str(), outer / "work");
    const Scene s = build_scene("bunny");
    ASSERT_EQ(s.meshes.at(0).mesh.triangles.size(), 1u);
    EXPECT_NEAR(s.meshes.at(0).mesh.bounds().sizes().maxCoeff(), 40.0f, 1e-4f);
  }
  fs::remove_all(outer);
}

TEST(BunnyData, RealBunnyIsScaledAndCentred) {
  const fs::path file = fs::path(INSPECT3D_SHARED_DATA) / "meshes/stanford-bunny.obj";
  if (!fs::exists(file)) GTEST_SKIP() << "shared data absent";
  const Scene s = build_named_scene("bunny", {{"path", file.string()}});
  const TriangleMesh& m = s.meshes.at(0).mesh;
  Eigen::AlignedBox3d box;
  for (const auto& t : m.triangles)
    for (int k = 0; k < 3; ++k) box.extend(m.vertices[t[k]].cast<double>());
  EXPECT_NEAR(box.sizes().maxCoeff(), 40.0, 1e-4);
  EXPECT_LT(box.center().norm(), 1e-4);
  // y-up file turned z-up: the README's extents are x 0.156, y 0.154 (up), z 0.121 (m-like).
  EXPECT_NEAR(box.sizes().z() / box.sizes().y(), 0.154 / 0.121, 0.01);
}

}  // namespace
}  // namespace inspect3d::sim
