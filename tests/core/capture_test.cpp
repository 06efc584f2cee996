// Capture manifest and loader: structure, canonical frame order, and every bad-input case the
// format document promises a clear message for.
#include "inspect3d/core/capture.hpp"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "inspect3d/core/atomic_file.hpp"
#include "inspect3d/core/error.hpp"
#include "inspect3d/core/image_io.hpp"

using namespace inspect3d;
namespace fs = std::filesystem;

namespace {

// A tiny capture: 1 camera 16x12, gray_code on a 32x8 projector (x only, with references).
class CaptureFixture : public ::testing::Test {
 protected:
  fs::path dir;
  CaptureManifest manifest;

  void SetUp() override {
    dir = fs::temp_directory_path() /
          ("inspect3d_capture_test_" +
           std::string(::testing::UnitTest::GetInstance()->current_test_info()->name()));
    fs::remove_all(dir);
    fs::create_directories(dir / "cam0");
    Rig rig = default_rig();
    rig.cameras[0].device.model.width = 16;
    rig.cameras[0].device.model.height = 12;
    manifest.rig = rig;
    manifest.sequence.family = "gray_code";
    manifest.sequence.projector_width = 32;
    manifest.sequence.projector_height = 8;
    manifest.frames = make_frames(manifest.sequence);
    CameraFrames cf;
    cf.camera = "cam0";
    for (size_t i = 0; i < manifest.frames.size(); ++i) {
      const std::string name = "cam0/f" + std::to_string(i) + ".png";
      ImageU8 img(16, 12, static_cast<std::uint8_t>(10 * i));
      write_png(dir / name, img);
      cf.files.push_back(name);
    }
    manifest.cameras.push_back(cf);
    write();
  }
  void TearDown() override { fs::remove_all(dir); }
  void write() { write_text_file(dir / "manifest.json", manifest_to_json(manifest).dump(2)); }
  nlohmann::json json() const { return manifest_to_json(manifest); }
  void write_json(const nlohmann::json& j) { write_text_file(dir / "manifest.json", j.dump()); }

  std::string load_error() {
    try {
      (void)load_capture(dir);
    } catch (const InputError& e) {
      return e.what();
    }
    return "";
  }
};

}  // namespace

TEST_F(CaptureFixture, LoadsFramesInCanonicalOrder) {
  const Capture cap = load_capture(dir);
  ASSERT_EQ(cap.frames.size(), 1u);
  ASSERT_EQ(cap.frames[0].size(), manifest.frames.size());
  EXPECT_FLOAT_EQ(cap.frames[0][3](0, 0), 30.0f);
}

TEST_F(CaptureFixture, AcceptsFramesListedInAnotherOrder) {
  // Real captures keep their own projection order (e.g. white/black last); the loader maps the
  // frames onto the canonical order by formula.
  std::reverse(manifest.frames.begin(), manifest.frames.end());
  std::reverse(manifest.cameras[0].files.begin(), manifest.cameras[0].files.end());
  write();
  const Capture cap = load_capture(dir);
  EXPECT_FLOAT_EQ(cap.frames[0][0](0, 0), 0.0f);  // canonical frame 0 (white) is file f0
  EXPECT_FLOAT_EQ(cap.frames[0][3](5, 5), 30.0f);
}

TEST_F(CaptureFixture, MissingManifestNamesTheFile) {
  fs::remove(dir / "manifest.json");
  EXPECT_NE(load_error().find("manifest.json"), std::string::npos);
}

TEST_F(CaptureFixture, MalformedJsonNamesTheFile) {
  std::ofstream(dir / "manifest.json") << "{\"format\": \"inspect3d-capture\", ";
  const std::string e = load_error();
  EXPECT_NE(e.find("manifest.json"), std::string::npos) << e;
  EXPECT_NE(e.find("malformed JSON"), std::string::npos) << e;
}

TEST_F(CaptureFixture, IncompleteManifestNamesTheField) {
  nlohmann::json j = json();
  j.erase("sequence");
  write_json(j);
  EXPECT_NE(load_error().find("sequence"), std::string::npos);
  j = json();
  j["cameras"][0].erase("files");
  write_json(j);
  EXPECT_NE(load_error().find("cameras[0].files"), std::string::npos);
}

TEST_F(CaptureFixture, MissingFrameFileNamesIt) {
  fs::remove(dir / "cam0/f2.png");
  const std::string e = load_error();
  EXPECT_NE(e.find("f2.png"), std::string::npos) << e;
  EXPECT_NE(e.find("no such file"), std::string::npos) << e;
}

TEST_F(CaptureFixture, CorruptFrameNamesIt) {
  std::ofstream(dir / "cam0/f1.png") << "not a png";
  EXPECT_NE(load_error().find("f1.png"), std::string::npos);
}

TEST_F(CaptureFixture, WrongFrameSizeNamesFileAndSizes) {
  write_png(dir / "cam0/f4.png", ImageU8(15, 12, 0));
  const std::string e = load_error();
  EXPECT_NE(e.find("f4.png"), std::string::npos) << e;
  EXPECT_NE(e.find("15x12"), std::string::npos) << e;
}

TEST_F(CaptureFixture, WrongBitDepthIsRejected) {
  write_png(dir / "cam0/f4.png", ImageU16(16, 12, 1000));
  EXPECT_NE(load_error().find("bit_depth"), std::string::npos);
  // 16-bit file holding values above the declared 10 bits.
  manifest.cameras[0].bit_depth = 10;
  write();
  for (size_t i = 0; i < manifest.frames.size(); ++i)
    write_png(dir / ("cam0/f" + std::to_string(i) + ".png"), ImageU16(16, 12, 1000));
  write_png(dir / "cam0/f5.png", ImageU16(16, 12, 4000));
  const std::string e = load_error();
  EXPECT_NE(e.find("f5.png"), std::string::npos) << e;
  EXPECT_NE(e.find("exceeds bit_depth 10"), std::string::npos) << e;
}

TEST_F(CaptureFixture, ExtraOrMissingFramesAreRejected) {
  manifest.cameras[0].files.pop_back();
  write();
  EXPECT_NE(load_error().find("cameras[0].files"), std::string::npos);
  nlohmann::json j = json();
  j["frames"].push_back(j["frames"][0]);
  j["cameras"][0]["files"].push_back("cam0/f0.png");
  write_json(j);
  EXPECT_NE(load_error().find("frames"), std::string::npos);
}

TEST_F(CaptureFixture, FramesFromADifferentSequenceAreRejected) {
  nlohmann::json j = json();
  j["frames"][4]["bit"] = 7;  // not a bit of this sequence
  write_json(j);
  const std::string e = load_error();
  EXPECT_NE(e.find("different sequence"), std::string::npos) << e;
  EXPECT_NE(e.find("frames[4]"), std::string::npos) << e;  // the entry to fix
}

TEST_F(CaptureFixture, NonFiniteCalibrationNamesTheField) {
  nlohmann::json j = json();
  j["rig"]["cameras"][0]["distortion"][0] = 12345.678;
  std::string text = j.dump();
  text.replace(text.find("12345.678"), 9, "1e400");  // valid JSON syntax, parses to +inf
  write_text_file(dir / "manifest.json", text);
  const std::string e = load_error();
  EXPECT_NE(e.find("manifest.json"), std::string::npos) << e;
  EXPECT_NE(e.find("1e400"), std::string::npos) << e;
}

TEST_F(CaptureFixture, UnknownCameraNameIsRejected) {
  nlohmann::json j = json();
  j["cameras"][0]["name"] = "camX";
  write_json(j);
  EXPECT_NE(load_error().find("camX"), std::string::npos);
}

TEST(Npy, RoundTripAndRejectsGarbage) {
  const fs::path p = fs::temp_directory_path() / "inspect3d_npy_test.npy";
  std::vector<float> v(2 * 3 * 2);
  for (size_t i = 0; i < v.size(); ++i) v[i] = 0.5f * i;
  write_npy(p, v, {2, 3, 2});
  const NpyArray a = read_npy(p);
  EXPECT_EQ(a.shape, (std::vector<size_t>{2, 3, 2}));
  EXPECT_EQ(a.data, v);
  std::ofstream(p) << "garbage";
  EXPECT_THROW((void)read_npy(p), InputError);
  fs::remove(p);
}

TEST(AtomicFile, FailedWriteLeavesNothingBehind) {
  const fs::path dir = fs::temp_directory_path() / "inspect3d_atomic_test";
  fs::remove_all(dir);
  EXPECT_THROW(write_directory_atomically(dir,
                                          [](const fs::path& tmp) {
                                            write_text_file(tmp / "a.txt", "x");
                                            throw InputError("boom");
                                          }),
               InputError);
  EXPECT_FALSE(fs::exists(dir));
  for (const auto& e : fs::directory_iterator(fs::temp_directory_path()))
    EXPECT_EQ(e.path().filename().string().find("inspect3d_atomic_test.tmp"), std::string::npos);
}
