// `inspect3d capture import` (issue 11, deliverable 3): manifests for frames another system wrote.
// The shared real sets are rebuilt from their image folders, the sequence and the calibration
// file alone, and must equal the manifests in data/real/ (written by
// scripts/make_real_manifests.py); bad input exits 2, names the culprit and writes nothing.
// Also `patterns --axes`.
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include "apps/cli_run.hpp"
#include "apps/small_rig.hpp"
#include "inspect3d/core/capture.hpp"
#include "inspect3d/core/image_io.hpp"

namespace fs = std::filesystem;
using namespace inspect3d;
using test::CliRun;

namespace {

class CaptureImportCli : public ::testing::Test {
 protected:
  fs::path dir = fs::temp_directory_path() /
                 ("inspect3d_capture_import_cli_" + std::to_string(::getpid()) + "_" +
                  ::testing::UnitTest::GetInstance()->current_test_info()->name());
  void SetUp() override { fs::create_directories(dir); }
  void TearDown() override { fs::remove_all(dir); }
  void write(const std::string& name, const std::string& text) const {
    std::ofstream(dir / name) << text;
  }
  CliRun run(const std::string& args) const { return test::run_cli("capture import " + args, dir); }
  // Bad input: exit 2, every culprit named on stderr, no capture written.
  void expect_bad_input(const CliRun& r, const std::vector<std::string>& culprits,
                        const std::string& out = "capture") const {
    EXPECT_EQ(r.exit_code, 2) << r.out << r.err;
    for (const std::string& c : culprits)
      EXPECT_NE(r.err.find(c), std::string::npos) << "'" << c << "' not in: " << r.err;
    EXPECT_FALSE(fs::exists(dir / out)) << out;
  }
};

// ---- the shared real sets --------------------------------------------------------------------

fs::path shared(const std::string& rel) {
  return fs::path(INSPECT3D_SHARED_DATA) / "structured-light" / rel;
}
fs::path real_manifest_dir(const std::string& set) {
  return fs::path(INSPECT3D_SOURCE_DIR) / "data/real" / set;
}

void expect_same_device(const PosedDevice& got, const PosedDevice& want, const std::string& name) {
  EXPECT_EQ(got.model.width, want.model.width) << name;
  EXPECT_EQ(got.model.height, want.model.height) << name;
  // Both are the file's numbers; rotations are re-orthonormalized by an SVD in the C++ reader
  // and (SLStudio's float32 Rp) by numpy's in the script, or not at all (statue), which moves an
  // orthonormal-to-1e-15 matrix by ~1e-16 (measured: <= 4.5e-16). 1e-12 leaves room for that
  // and nothing else: a wrong device or a swapped camera differs by > 1e-3.
  EXPECT_LT((got.model.K - want.model.K).cwiseAbs().maxCoeff(), 1e-12) << name;
  for (size_t i = 0; i < 5; ++i)
    EXPECT_NEAR(got.model.distortion[i], want.model.distortion[i], 1e-12) << name << " d" << i;
  EXPECT_LT((got.dev_from_world.matrix() - want.dev_from_world.matrix()).cwiseAbs().maxCoeff(),
            1e-12)
      << name;
}

// Same rig geometry, sequence, frame formulas (in file order), bit depths and files (resolved).
// One difference is expected and checked as such: data/real's manifests give every camera
// "sensor": {"bits": 8}, which no calibration file states; the import does not invent it, so
// reconstruct estimates the image noise from the frames (capture-format.md §3.3).
void expect_same_manifest(const fs::path& got_dir, const fs::path& want_dir) {
  const CaptureManifest got = load_manifest(got_dir), want = load_manifest(want_dir);
  EXPECT_EQ(sequence_to_json(got.sequence), sequence_to_json(want.sequence));
  ASSERT_EQ(got.frames.size(), want.frames.size());
  for (size_t k = 0; k < got.frames.size(); ++k)
    EXPECT_TRUE(same_formula(got.frames[k], want.frames[k]))
        << "frame " << k << ": " << frame_to_json(got.frames[k]) << " vs "
        << frame_to_json(want.frames[k]);
  ASSERT_EQ(got.rig.cameras.size(), want.rig.cameras.size());
  for (size_t c = 0; c < got.rig.cameras.size(); ++c) {
    const RigCamera &g = got.rig.cameras[c], &w = want.rig.cameras[c];
    EXPECT_EQ(g.name, w.name);
    expect_same_device(g.device, w.device, g.name);
    EXPECT_FALSE(g.sensor_given) << g.name;
    EXPECT_TRUE(w.sensor_given && w.sensor.bits == 8) << w.name;
    const CameraFrames &gf = got.cameras[c], &wf = want.cameras[c];
    EXPECT_EQ(gf.camera, wf.camera);
    EXPECT_EQ(gf.bit_depth, wf.bit_depth);
    ASSERT_EQ(gf.files.size(), wf.files.size());
    for (size_t k = 0; k < gf.files.size(); ++k)
      EXPECT_EQ(fs::canonical(got_dir / gf.files[k]), fs::canonical(want_dir / wf.files[k]))
          << gf.camera << " frame " << k;
  }
  const RigProjector &gp = got.rig.projector, &wp = want.rig.projector;
  EXPECT_EQ(gp.calibrated, wp.calibrated);
  EXPECT_EQ(gp.name, wp.name);
  if (wp.calibrated)
    expect_same_device(gp.device, wp.device, gp.name);
  else
    EXPECT_EQ(gp.device.model.width * 10000 + gp.device.model.height,
              wp.device.model.width * 10000 + wp.device.model.height);
}

// The manifest's frames must be where the test looks (data/real's paths assume ../shared/data).
bool real_set_available(const std::string& set) {
  const fs::path d = real_manifest_dir(set);
  const CaptureManifest m = load_manifest(d);
  return fs::exists(d / m.cameras[0].files[0]);
}

}  // namespace

// Statue (README §1): two cameras in one folder, 1-based numbers, OpenCV's order (white and black
// last) and file names swapped relative to the calibration.
TEST_F(CaptureImportCli, StatueEqualsTheSharedManifest) {
  if (!fs::exists(shared("statue/calibrationParameters.yml")) || !real_set_available("statue"))
    GTEST_SKIP() << "statue data not available";
  write("seq.json",
        R"({"sequence": {"family": "gray_code", "projector_width": 1280, "projector_height": 800,
            "axes": ["x", "y"], "stripe_px": 1, "complements": true, "references": true}})");
  const std::string images = shared("statue/statue_front_side").string();
  const CliRun r = run("'" + images + "' --sequence seq.json --rig '" +
                       shared("statue/calibrationParameters.yml").string() +
                       "' --rig-names cam2,cam1 --camera 'cam1=pattern_cam1_*.jpg' "
                       "--camera 'cam2=pattern_cam2_*.jpg' --order 'gray*,white,black' -o capture");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  expect_same_manifest(dir / "capture", real_manifest_dir("statue"));
  // The table says which file holds which formula: im10 (not im2) is frame 9.
  EXPECT_NE(r.out.find("    9  gray_bit x bit 6, inverted, stripe 1 px"), std::string::npos)
      << r.out;
  EXPECT_NE(r.out.find("pattern_cam1_im10.jpg  pattern_cam2_im10.jpg"), std::string::npos);
  EXPECT_NE(r.out.find("constant 1 (white)"), std::string::npos);
}

// SLStudio's skull sets (README §2): one camera, the projector calibrated in calibration.xml,
// the sequences in projection order; the projector size comes from the rig.
TEST_F(CaptureImportCli, SlstudioSkullSetsEqualTheSharedManifests) {
  const fs::path xml = shared("slstudio/calibration/calibration.xml");
  if (!fs::exists(xml) || !real_set_available("slstudio-skull_gray"))
    GTEST_SKIP() << "SLStudio data not available";
  const std::vector<std::pair<std::string, std::string>> sets = {
      // The LSB is not projected: bits 10..1 of the 11-bit code = 10 bits of floor(x / 2).
      {"skull_gray", R"({"family": "gray_code", "stripe_px": 2, "gray_bits": 10,
                         "complements": false, "references": true})"},
      {"skull_2x3", R"({"family": "multi_frequency", "steps": 3, "periods_px": [114, 1824]})"},
      {"skull_3ps", R"({"family": "phase_shift", "steps": 3, "periods_px": [1824]})"}};
  for (const auto& [set, sequence] : sets) {
    write(set + ".json", sequence);
    const std::string images = shared("slstudio/" + set).string();
    const CliRun r =
        run("'" + images + "' --sequence " + set + ".json --rig '" + xml.string() + "' -o " + set);
    ASSERT_EQ(r.exit_code, 0) << set << ": " << r.err;
    expect_same_manifest(dir / set, real_manifest_dir("slstudio-" + set));
  }
  // The frames themselves, as reconstruct would load them.
  const Capture got = load_capture(dir / "skull_3ps");
  const Capture want = load_capture(real_manifest_dir("slstudio-skull_3ps"));
  ASSERT_EQ(got.frames[0].size(), 3u);
  for (size_t k = 0; k < 3; ++k) EXPECT_EQ(got.frames[0][k].pixels, want.frames[0][k].pixels) << k;
}

// ---- small synthetic captures: the checks ----------------------------------------------------

class CaptureImportChecks : public CaptureImportCli {
 protected:
  void SetUp() override {
    CaptureImportCli::SetUp();
    test::write_small_rig(dir);  // cam0 160x120, projector 128x96 (calibrated)
    write("seq.json", R"({"family": "phase_shift", "steps": 3, "periods_px": [128]})");
    fs::create_directories(dir / "images");
    for (const char* name : {"f1.png", "f2.png", "f3.png"}) write_frame(name, 160, 120);
  }
  void write_frame(const std::string& name, int w, int h) const {
    ImageU8 img(w, h);
    for (size_t i = 0; i < img.pixels.size(); ++i) img.pixels[i] = static_cast<uint8_t>(i % 200);
    write_png(dir / "images" / name, img);
  }
  CliRun import(const std::string& extra = "") const {
    return run("images --sequence seq.json --rig small_rig.json -o capture " + extra);
  }
};

TEST_F(CaptureImportChecks, WritesAManifestThatLoads) {
  const CliRun r = import("--json");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const nlohmann::json j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["status"], "ok");
  ASSERT_EQ(j["frames"].size(), 3u);
  EXPECT_EQ(j["frames"][2]["files"]["cam0"], "f3.png");
  EXPECT_EQ(j["frames"][2]["formula"]["kind"], "sinusoid");
  EXPECT_EQ(j["cameras"][0]["width"], 160);
  const Capture cap = load_capture(dir / "capture");
  EXPECT_EQ(cap.manifest.cameras[0].files[0], "../images/f1.png");
  EXPECT_EQ(cap.manifest.sequence.projector_width, 128);  // from the rig
  // A second import replaces the first (inspect3d wrote it), here in a file order of its own:
  // f1.png holds step k = 2, f2.png k = 0, f3.png k = 1; inline indices or an order file.
  ASSERT_EQ(import("--order 2,0,1").exit_code, 0);
  const CaptureManifest inline_order = load_manifest(dir / "capture");
  EXPECT_NEAR(inline_order.frames[0].phase_rad, 4.18879, 1e-5);
  EXPECT_NEAR(inline_order.frames[1].phase_rad, 0.0, 1e-12);
  write("order.json", R"({"order": [2, 0, 1]})");
  ASSERT_EQ(import("--order order.json").exit_code, 0);
  const CaptureManifest file_order = load_manifest(dir / "capture");
  for (size_t k = 0; k < 3; ++k)
    EXPECT_TRUE(same_formula(inline_order.frames[k], file_order.frames[k])) << k;
}

// Two cameras, one folder each named like the camera: no --camera needed; a folder named
// otherwise is given with --camera NAME=FOLDER.
TEST_F(CaptureImportChecks, OneFolderPerCamera) {
  nlohmann::json rig = nlohmann::json::parse(test::slurp(dir / "small_rig.json"));
  nlohmann::json second = rig["cameras"][0];
  second["name"] = "cam1";
  second["t"] = {-20.0, 0.0, 0.0};
  rig["cameras"].push_back(second);
  write("two.json", rig.dump());
  fs::create_directories(dir / "two");
  fs::rename(dir / "images", dir / "two/cam0");
  fs::create_directories(dir / "two/cam1");
  for (const char* f : {"f1.png", "f2.png", "f3.png"})
    fs::copy_file(dir / "two/cam0" / f, dir / "two/cam1" / f);
  const CliRun r = run("two --sequence seq.json --rig two.json -o capture");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("cam0/f2.png  cam1/f2.png"), std::string::npos) << r.out;
  const CaptureManifest m = load_manifest(dir / "capture");
  ASSERT_EQ(m.cameras.size(), 2u);
  EXPECT_EQ(m.cameras[1].files[2], "../two/cam1/f3.png");
  fs::rename(dir / "two/cam1", dir / "two/right");
  expect_bad_input(run("two --sequence seq.json --rig two.json -o other"), {"cam1/", "--camera"},
                   "other");
  EXPECT_EQ(run("two --sequence seq.json --rig two.json --camera cam0=cam0 --camera cam1=right "
                "-o other")
                .exit_code,
            0);
}

TEST_F(CaptureImportChecks, MissingFolder) {
  expect_bad_input(run("nowhere --sequence seq.json --rig small_rig.json -o capture"),
                   {"nowhere", "does not exist"});
}

TEST_F(CaptureImportChecks, WrongCount) {
  write_frame("f4.png", 160, 120);
  expect_bad_input(import(), {"images", "4 frame files", "f1.png .. f4.png", "3 frames"});
}

TEST_F(CaptureImportChecks, MismatchedSize) {
  write_frame("f2.png", 100, 80);
  expect_bad_input(import(), {"small_rig.json", "f2.png", "100x80", "160x120"});
}

TEST_F(CaptureImportChecks, UnreadableImage) {
  // A PNG header of the right size with the image data cut off.
  const std::string png = test::slurp(dir / "images/f2.png");
  std::ofstream(dir / "images/f2.png", std::ios::binary) << png.substr(0, 60);
  expect_bad_input(import(), {"f2.png"});
}

TEST_F(CaptureImportChecks, UnknownSequence) {
  expect_bad_input(run("images --sequence no_such_family --rig small_rig.json -o capture"),
                   {"no_such_family", "unknown pattern family"});
  expect_bad_input(run("images --sequence missing.json --rig small_rig.json -o capture"),
                   {"missing.json"});
}

TEST_F(CaptureImportChecks, BadRuleCameraAndRig) {
  expect_bad_input(import("--order 'white,*'"), {"--order white,*", "order[0]", "takes no frame"});
  expect_bad_input(import("--camera cam9=images"), {"cam9", "small_rig.json"});
  expect_bad_input(run("images --sequence seq.json --rig nothere.yml -o capture"), {"nothere.yml"});
  // A projector size other than the rig's calibrated projector.
  write("seq640.json", R"({"family": "phase_shift", "steps": 3, "periods_px": [640],
                           "projector_width": 640, "projector_height": 480})");
  expect_bad_input(run("images --sequence seq640.json --rig small_rig.json -o capture"),
                   {"small_rig.json", "128x96", "640x480"});
}

// A failed import leaves the capture that was there as it was.
TEST_F(CaptureImportChecks, FailureKeepsThePreviousCapture) {
  ASSERT_EQ(import().exit_code, 0);
  const std::string before = test::slurp(dir / "capture/manifest.json");
  write_frame("f4.png", 160, 120);
  EXPECT_EQ(import().exit_code, 2);
  EXPECT_EQ(test::slurp(dir / "capture/manifest.json"), before);
}

// Frames whose content is known: the projector's own pattern PNGs, copied as a 64x32 camera's
// shots in a shuffled order (shot1 .. shot24, so the natural order crosses 9 -> 10), with the
// patterns' sequence.json frames listed in that order as the order file. Loaded in canonical
// order, frame g must then be pattern g, pixel for pixel: a wrong sort or order mapping would
// put another pattern there.
TEST_F(CaptureImportCli, ShuffledPatternsComeBackInProjectionOrder) {
  const CliRun p =
      test::run_cli("patterns -s gray_code --width 64 --height 32 --axes x,y -o proj", dir);
  ASSERT_EQ(p.exit_code, 0) << p.err;
  const nlohmann::json seq = nlohmann::json::parse(test::slurp(dir / "proj/sequence.json"));
  const size_t n = seq["frames"].size();
  ASSERT_EQ(n, 24u);  // white, black, 6 x bits and 5 y bits with complements
  fs::create_directories(dir / "shots");
  nlohmann::json order = {{"frames", nlohmann::json::array()}};
  for (size_t k = 0; k < n; ++k) {
    const size_t g = (k * 7 + 3) % n;  // 7 and 24 are coprime: a permutation
    fs::copy_file(dir / "proj" / seq["frames"][g]["file"].get<std::string>(),
                  dir / "shots" / ("shot" + std::to_string(k + 1) + ".png"));
    order["frames"].push_back(seq["frames"][g]);
  }
  write("order.json", order.dump());
  Rig rig = default_rig();
  rig.cameras[0].device.model.width = rig.projector.device.model.width = 64;
  rig.cameras[0].device.model.height = rig.projector.device.model.height = 32;
  write("rig.json", rig_to_json(rig).dump());
  const CliRun r =
      run("shots --sequence proj/sequence.json --rig rig.json --order order.json -o cap");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const Capture cap = load_capture(dir / "cap");
  ASSERT_EQ(cap.frames[0].size(), n);
  for (size_t g = 0; g < n; ++g) {
    char name[48];
    std::snprintf(name, sizeof name, "pattern_%03zu.png", g);
    EXPECT_EQ(cap.frames[0][g].pixels, read_gray_image(dir / "proj" / name).values.pixels) << g;
  }
}

// ---- patterns --axes -------------------------------------------------------------------------

TEST_F(CaptureImportCli, PatternsAxes) {
  const CliRun r =
      test::run_cli("patterns -s gray_code --width 16 --height 8 --axes y,x -o p", dir);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const nlohmann::json j = nlohmann::json::parse(test::slurp(dir / "p/sequence.json"));
  EXPECT_EQ(j["sequence"]["axes"], nlohmann::json({"y", "x"}));
  // white, black, then y bits 2..0 and x bits 3..0 with complements: 2 + 6 + 8 frames.
  ASSERT_EQ(j["frames"].size(), 16u);
  EXPECT_EQ(j["frames"][2]["axis"], "y");
  EXPECT_EQ(j["frames"][8]["axis"], "x");
  EXPECT_TRUE(fs::exists(dir / "p/pattern_015.png"));
  for (const char* bad : {"z", "x,x", "x,"}) {
    const CliRun b =
        test::run_cli(std::string("patterns -s gray_code --axes ") + bad + " -o q", dir);
    EXPECT_EQ(b.exit_code, 2) << bad;
    EXPECT_NE(b.err.find("--axes"), std::string::npos) << b.err;
    EXPECT_FALSE(fs::exists(dir / "q"));
  }
}
