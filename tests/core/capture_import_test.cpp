// Capture import's steps (core/capture_import.hpp): natural order of file names, the files of a
// camera, the order rules, the frame count and the checks of every frame file.
#include "inspect3d/core/capture_import.hpp"

#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include "inspect3d/core/error.hpp"
#include "inspect3d/core/image_io.hpp"

using namespace inspect3d;
namespace fs = std::filesystem;
using nlohmann::json;

namespace {

class CaptureImportDir : public ::testing::Test {
 protected:
  fs::path dir =
      fs::temp_directory_path() / ("inspect3d_capture_import_" + std::to_string(::getpid()) + "_" +
                                   ::testing::UnitTest::GetInstance()->current_test_info()->name());
  void SetUp() override { fs::create_directories(dir); }
  void TearDown() override { fs::remove_all(dir); }
  void touch(const fs::path& rel) const {
    fs::create_directories((dir / rel).parent_path());
    std::ofstream(dir / rel) << "x";
  }
  std::vector<std::string> names(const CameraSource& s) const {
    std::vector<std::string> out;
    for (const fs::path& p : list_camera_files(dir, s)) out.push_back(p.filename().string());
    return out;
  }
};

// The message of the InputError that `f` throws ("" when it throws none).
template <class F>
std::string error_of(F f) {
  try {
    f();
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

// gray_code over x and y of a 16x8 projector, with complements and references: white, black,
// then x bits 3..0 and y bits 2..0, each pattern then inverse (16 frames).
SequenceSpec small_gray() {
  SequenceSpec s;
  s.family = "gray_code";
  s.projector_width = 16;
  s.projector_height = 8;
  s.axes = {Axis::X, Axis::Y};
  return s;
}

}  // namespace

// Numbers by value, the rest byte by byte; the order is strict and total.
TEST(NaturalOrder, NumbersByValue) {
  std::vector<std::string> v = {"im10.jpg", "im2.jpg", "im1.jpg", "im44.jpg", "im3.jpg"};
  std::sort(v.begin(), v.end(), natural_less);
  EXPECT_EQ(v, (std::vector<std::string>{"im1.jpg", "im2.jpg", "im3.jpg", "im10.jpg", "im44.jpg"}));
  EXPECT_TRUE(natural_less("frame_9.png", "frame_010.png"));
  EXPECT_TRUE(natural_less("cam1_im44", "cam2_im1"));  // the first difference decides
  EXPECT_TRUE(natural_less("a", "a1"));
  EXPECT_TRUE(natural_less("a1", "b"));
  // Equal values with different zero padding: byte order breaks the tie, one way only.
  EXPECT_TRUE(natural_less("im01", "im1"));
  EXPECT_FALSE(natural_less("im1", "im01"));
  EXPECT_FALSE(natural_less("im1", "im1"));
  // Longer than any integer type: compared by digits, no overflow.
  EXPECT_TRUE(natural_less("x99999999999999999999999", "x100000000000000000000000"));
}

TEST_F(CaptureImportDir, FolderListsImagesInNaturalOrder) {
  for (const char* f : {"cam0/f10.png", "cam0/f2.PNG", "cam0/f1.jpg", "cam0/notes.txt",
                        "cam0/.f0.png", "cam0/sub/f3.png"})
    touch(f);
  EXPECT_EQ(names({"cam0", ""}), (std::vector<std::string>{"f1.jpg", "f2.PNG", "f10.png"}));
  EXPECT_EQ(names({"left", "cam0"}), names({"cam0", ""}));
}

TEST_F(CaptureImportDir, GlobSelectsOneCameraOfASharedFolder) {
  for (int i = 1; i <= 12; ++i) {
    touch("both/pattern_cam1_im" + std::to_string(i) + ".jpg");
    touch("both/pattern_cam2_im" + std::to_string(i) + ".jpg");
  }
  const std::vector<std::string> cam2 = names({"cam2", "both/pattern_cam2_*.jpg"});
  ASSERT_EQ(cam2.size(), 12u);
  EXPECT_EQ(cam2.front(), "pattern_cam2_im1.jpg");
  EXPECT_EQ(cam2[9], "pattern_cam2_im10.jpg");
  EXPECT_EQ(names({"cam1", "both/pattern_cam1_im1[0-2].jpg"}).size(), 3u);
  EXPECT_NE(error_of([&] {
              (void)names({"cam1", "both/*.bmp"});
            }).find("both/*.bmp"),
            std::string::npos);
  EXPECT_NE(error_of([&] {
              (void)names({"cam1", "nowhere/*.jpg"});
            }).find("no such folder"),
            std::string::npos);
}

TEST_F(CaptureImportDir, DefaultSources) {
  touch("f1.png");
  // One camera, no folder of its name: the images folder itself.
  const std::vector<CameraSource> one = default_camera_sources(dir, {"cam0"});
  ASSERT_EQ(one.size(), 1u);
  EXPECT_EQ(names(one[0]), std::vector<std::string>{"f1.png"});
  // Two cameras need a folder each; the message names the missing one.
  touch("left/f1.png");
  const std::string e = error_of([&] { (void)default_camera_sources(dir, {"left", "right"}); });
  EXPECT_NE(e.find("right/"), std::string::npos) << e;
  EXPECT_NE(e.find("--camera"), std::string::npos) << e;
  touch("right/f1.png");
  EXPECT_EQ(default_camera_sources(dir, {"left", "right"}).size(), 2u);
  EXPECT_NE(error_of([&] {
              (void)default_camera_sources(dir / "none", {"cam0"});
            }).find("does not exist"),
            std::string::npos);
}

// OpenCV GrayCodePattern order (code frames, then white, black) from three role globs.
TEST(FrameOrder, RoleGlobsTakeFramesInTurn) {
  const std::vector<FrameSpec> g = make_frames(small_gray());
  ASSERT_EQ(g.size(), 16u);
  const std::vector<int> order = frame_order(g, json{"gray*", "white", "black"}, "test");
  ASSERT_EQ(order.size(), g.size());
  for (size_t k = 0; k < 14; ++k) EXPECT_EQ(order[k], static_cast<int>(k) + 2);
  EXPECT_EQ(g[order[14]].role, "white");
  EXPECT_EQ(g[order[15]].role, "black");
  // The same by index and by formula, and "*" taking the rest in projection order.
  json by_object = json::array();
  for (int i : order) by_object.push_back(frame_to_json(g[i]));
  EXPECT_EQ(frame_order(g, json{{"frames", by_object}}, "test"), order);
  EXPECT_EQ(frame_order(g, json{{"order", json::array({"gray y*", "*"})}}, "test")[0], 10);
  json by_index = json::array();
  for (int i : order) by_index.push_back(i);
  EXPECT_EQ(frame_order(g, by_index, "test"), order);
  // No rules: projection order.
  EXPECT_EQ(frame_order(g, json::array(), "test")[5], 5);
}

TEST(FrameOrder, BadRulesNameTheRule) {
  const std::vector<FrameSpec> g = make_frames(small_gray());
  std::string e = error_of([&] { (void)frame_order(g, json{"gray*", "whte", "*"}, "o.json"); });
  EXPECT_NE(e.find("order[1]"), std::string::npos) << e;
  EXPECT_NE(e.find("\"white\""), std::string::npos) << e;  // lists what is left
  e = error_of([&] { (void)frame_order(g, json{"gray*"}, "o.json"); });
  EXPECT_NE(e.find("\"white\", \"black\""), std::string::npos) << e;
  e = error_of([&] { (void)frame_order(g, json{0, 0, "*"}, "o.json"); });
  EXPECT_NE(e.find("order[1]"), std::string::npos) << e;  // frame 0 already taken
  e = error_of([&] { (void)frame_order(g, json{99}, "o.json"); });
  EXPECT_NE(e.find("0..15"), std::string::npos) << e;
  e = error_of([&] { (void)frame_order(g, json{{"order", 3}}, "o.json"); });
  EXPECT_NE(e.find("o.json"), std::string::npos) << e;
}

TEST(SplitList, EmptyItemsAreErrors) {
  EXPECT_EQ(split_list("a,b*", "--order"), (std::vector<std::string>{"a", "b*"}));
  EXPECT_TRUE(split_list("", "--order").empty());
  EXPECT_NE(error_of([] { (void)split_list("a,,b", "--order"); }).find("--order"),
            std::string::npos);
  EXPECT_FALSE(error_of([] { (void)split_list("a,", "--order"); }).empty());
}

TEST_F(CaptureImportDir, ManifestCountsAndFileChecks) {
  SequenceSpec s;
  s.family = "phase_shift";
  s.steps = 3;
  s.projector_width = 16;
  s.projector_height = 8;
  s.periods_px = {16};
  ImportedCamera cam{"cam0", "frames/", {}};
  for (int k = 0; k < 3; ++k) {
    ImageU8 img(4, 3);
    std::fill(img.pixels.begin(), img.pixels.end(), static_cast<uint8_t>(10 * k));
    cam.files.push_back(dir / ("f" + std::to_string(k) + ".png"));
    write_png(cam.files.back(), img);
  }
  Rig rig;
  CaptureManifest m = imported_manifest(rig, s, {2, 0, 1}, {cam});
  ASSERT_EQ(m.frames.size(), 3u);
  EXPECT_DOUBLE_EQ(m.frames[0].phase_rad, make_frames(s)[2].phase_rad);  // file 0 holds frame 2
  check_frame_files(m);
  EXPECT_EQ(m.cameras[0].bit_depth, 8);
  EXPECT_NE(error_of([&] { check_frame_files(m, 12); }).find("8-bit files cannot"),
            std::string::npos);
  // Relative paths, as a capture folder beside the frames lists them.
  EXPECT_EQ(with_paths_relative_to(m, dir / "capture").cameras[0].files[1], "../f1.png");
  // A file too few: the message names the source and both counts.
  ImportedCamera short_cam = cam;
  short_cam.files.pop_back();
  const std::string e = error_of([&] { (void)imported_manifest(rig, s, {0, 1, 2}, {short_cam}); });
  EXPECT_NE(e.find("frames/"), std::string::npos) << e;
  EXPECT_NE(e.find("2 frame files"), std::string::npos) << e;
  EXPECT_NE(e.find("3 frames"), std::string::npos) << e;
  // An unreadable frame and a 16-bit frame among 8-bit ones are named.
  std::ofstream(cam.files[1]) << "not a png";
  EXPECT_NE(error_of([&] { check_frame_files(m); }).find("f1.png"), std::string::npos);
  write_png(cam.files[1], ImageU16(4, 3));
  EXPECT_NE(error_of([&] { check_frame_files(m); }).find("16-bit file"), std::string::npos);
}

TEST(DescribeFormula, NamesEveryNumber) {
  const std::vector<FrameSpec> g = make_frames(small_gray());
  EXPECT_EQ(describe_formula(g[0]), "constant 1 (white)");
  EXPECT_EQ(describe_formula(g[3]), "gray_bit x bit 3, inverted, stripe 1 px");
  FrameSpec shifted = g[3];
  shifted.offset_px = 0.25;  // Gray edges off the phase wrap (SequenceSpec::gray_offset_px)
  EXPECT_EQ(describe_formula(shifted),
            "gray_bit x bit 3, inverted, stripe 1 px, edges offset 0.25 px");
  FrameSpec f;
  f.kind = FrameSpec::Kind::Sinusoid;
  f.period_px = 114;
  f.phase_rad = 2.0943951;
  EXPECT_EQ(describe_formula(f), "sinusoid x period 114 px phase 2.0944 rad");
}
