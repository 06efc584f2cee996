// Regression tests for the "further findings" of issue 7 (../shared/repros/README.md): sizes and
// counts from files and flags are bounded (core/limits.hpp) and checked before anything is
// allocated, JSON integers are range-checked instead of wrapped, and a frame's size comes from
// its header before it is decoded.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>

#include "core/io_test_util.hpp"
#include "inspect3d/core/atomic_file.hpp"
#include "inspect3d/core/capture.hpp"
#include "inspect3d/core/image_io.hpp"
#include "inspect3d/core/json_util.hpp"
#include "inspect3d/core/limits.hpp"
#include "inspect3d/core/pattern.hpp"
#include "inspect3d/core/rig.hpp"

using namespace inspect3d;
namespace fs = std::filesystem;
using inspect3d::test::append_big_endian;
using inspect3d::test::expect_input_error;

namespace {

fs::path repro(const std::string& name) {
  return fs::path(INSPECT3D_SOURCE_DIR) / "tests" / "data" / "repros" / name;
}

// A PNG written byte by byte (ISO/IEC 15948), independent of the code under test: CRC-32 and
// Adler-32 bit by bit, the pixels in one stored (uncompressed) deflate block.
std::uint32_t crc32_of(const std::string& bytes) {
  std::uint32_t c = 0xFFFFFFFFu;
  for (unsigned char b : bytes) {
    c ^= b;
    for (int k = 0; k < 8; ++k) c = (c >> 1) ^ (0xEDB88320u & (0u - (c & 1u)));
  }
  return c ^ 0xFFFFFFFFu;
}

std::string chunk(const std::string& type, const std::string& data) {
  std::string out;
  append_big_endian(out, static_cast<std::uint32_t>(data.size()));
  out += type + data;
  append_big_endian(out, crc32_of(type + data));
  return out;
}

/// 8-bit gray PNG whose IHDR says width x height, holding the rows of `rows` (filter byte 0 +
/// one byte per pixel, each row `row_width` px): a genuine image when the sizes agree.
std::string gray_png(std::uint32_t width, std::uint32_t height, int row_width, int row_count) {
  std::string raw;
  for (int y = 0; y < row_count; ++y) {
    raw.push_back('\0');
    for (int x = 0; x < row_width; ++x) raw.push_back(static_cast<char>(x + 10 * y));
  }
  std::string z = "\x78\x01\x01";  // zlib header, final stored block
  const auto len = static_cast<std::uint16_t>(raw.size());
  z += std::string{static_cast<char>(len & 0xff), static_cast<char>(len >> 8),
                   static_cast<char>(~len & 0xff), static_cast<char>((~len >> 8) & 0xff)};
  z += raw;
  std::uint32_t a = 1, b = 0;
  for (unsigned char c : raw) a = (a + c) % 65521, b = (b + a) % 65521;
  append_big_endian(z, (b << 16) | a);
  std::string ihdr;
  append_big_endian(ihdr, width);
  append_big_endian(ihdr, height);
  ihdr += std::string("\x08\x00\x00\x00\x00", 5);  // 8-bit, gray, deflate, no filter, no interlace
  return std::string("\x89PNG\r\n\x1a\n", 8) + chunk("IHDR", ihdr) + chunk("IDAT", z) +
         chunk("IEND", "");
}

class InputLimits : public inspect3d::test::ScratchDir {};

}  // namespace

TEST_F(InputLimits, HandMadePngDecodesToItsPixels) {
  // Checks the helper: the same bytes with a matching header are a valid 40 x 30 image.
  const fs::path p = write_raw("small.png", gray_png(40, 30, 40, 30));
  EXPECT_EQ(read_image_header(p).width, 40);
  const GrayImageFile img = read_gray_image(p);
  ASSERT_TRUE(img.values.same_size(40, 30));
  EXPECT_EQ(img.values(7, 3), 37.0f);
}

TEST_F(InputLimits, HugePngIsRejectedFromItsHeaderBeforeDecoding) {
  // 20000 x 20000 (400 M px > 2^28) stated in IHDR, with only 40 x 30 px of data: had it been
  // decoded, the error would be a decode failure (and 400 MB allocated), not the size.
  const fs::path p = write_raw("huge.png", gray_png(20000, 20000, 40, 30));
  expect_input_error([&] { (void)read_image_header(p); }, p,
                     "PNG size: 20000 x 20000 px exceeds the limit of 268435456 pixels");
  expect_input_error([&] { (void)read_gray_image(p); }, p, "20000 x 20000 px exceeds");
  const fs::path wide = write_raw("wide.png", gray_png(40000, 2, 40, 30));
  expect_input_error([&] { (void)read_gray_image(wide); }, wide, "32768 px per side");
}

TEST_F(InputLimits, CaptureFrameOfTheWrongSizeIsRejectedBeforeDecoding) {
  // The steps reproducer made valid (3 steps), with one frame that claims 20000 x 20000 and one
  // that is 9 x 6 for the 8 x 6 camera.
  nlohmann::json m = json_util::load_file(repro("manifest-oom-steps-2e9.json"));
  m["sequence"]["steps"] = 3;
  fs::create_directories(path("cap/cam0"));
  write_text_file(path("cap/manifest.json"), m.dump());
  write_raw("cap/cam0/f8_000.png", gray_png(20000, 20000, 8, 6));
  write_raw("cap/cam0/f8_001.png", gray_png(8, 6, 8, 6));
  write_raw("cap/cam0/f8_002.png", gray_png(8, 6, 8, 6));
  expect_input_error([&] { (void)load_capture(path("cap")); }, path("cap/cam0/f8_000.png"),
                     "20000 x 20000 px exceeds");
  write_raw("cap/cam0/f8_000.png", gray_png(9, 6, 9, 6));
  expect_input_error([&] { (void)load_capture(path("cap")); }, path("cap/cam0/f8_000.png"),
                     "frame is 9x6 but camera \"cam0\" is 8x6");
  write_raw("cap/cam0/f8_000.png", gray_png(8, 6, 8, 6));
  EXPECT_EQ(load_capture(path("cap")).frames[0].size(), 3u);
}

TEST_F(InputLimits, TruncatedOrCorruptPngIsAnInputErrorWithNothingOnStderr) {
  const std::string png = gray_png(40, 30, 40, 30);
  const fs::path cut = write_raw("cut.png", png.substr(0, png.size() / 2));
  testing::internal::CaptureStderr();
  expect_input_error([&] { (void)read_gray_image(cut); }, cut, "truncated PNG");
  std::string damaged = png;
  damaged[png.size() / 2] ^= 0x55;  // inside IDAT
  const fs::path bad = write_raw("bad.png", damaged);
  expect_input_error([&] { (void)read_gray_image(bad); }, bad, "CRC mismatch in chunk 'IDAT'");
  // libpng used to print "libpng error: Read Error" before the proper message.
  EXPECT_EQ(testing::internal::GetCapturedStderr(), "");
}

TEST_F(InputLimits, JpegAndBmpSizesComeFromTheirHeaders) {
  cv::Mat img(23, 37, CV_8UC1, cv::Scalar(128));
  for (const char* name : {"a.jpg", "a.bmp"}) {
    ASSERT_TRUE(cv::imwrite(path(name).string(), img));
    const ImageHeader h = read_image_header(path(name));
    EXPECT_EQ(h.width, 37) << name;
    EXPECT_EQ(h.height, 23) << name;
    EXPECT_TRUE(read_gray_image(path(name)).values.same_size(37, 23)) << name;
  }
  const fs::path other = write_raw("a.pgm", "P5\n37 23\n255\n");
  expect_input_error([&] { (void)read_image_header(other); }, other, "not a PNG, JPEG or BMP");
}

TEST_F(InputLimits, RigIntegersAreRangeCheckedNotWrapped) {
  // 4294967456 = 2^32 + 160 used to become a width of 160.
  nlohmann::json rig = json_util::load_file(repro("cli-small_rig.json"));
  std::string text = rig.dump();
  text.replace(text.find("\"width\":160"), 11, "\"width\":4294967456");
  const fs::path p = write_raw("rig.json", text);
  expect_input_error([&] { (void)load_rig(p); }, p,
                     "cameras[0].width: integer 4294967456 is outside the range");
}

TEST_F(InputLimits, HugeCameraIsRejectedByTheRig) {
  // A 100000^2 camera used to render until std::bad_alloc.
  nlohmann::json rig = json_util::load_file(repro("cli-small_rig.json"));
  rig["cameras"][0]["width"] = 100000;
  rig["cameras"][0]["height"] = 100000;
  const fs::path p = write_raw("rig.json", rig.dump());
  expect_input_error([&] { (void)load_rig(p); }, p,
                     "cameras[0].width/height: 100000 x 100000 px exceeds the limit of 32768");
  rig["cameras"][0]["width"] = 32768;  // each side allowed, but 2^30 px in all is not
  rig["cameras"][0]["height"] = 32768;
  write_raw("rig.json", rig.dump());
  expect_input_error([&] { (void)load_rig(p); }, p, "exceeds the limit of 268435456 pixels");
}

TEST(InputLimitsJson, IntegersOutsideIntAreErrorsNamingTheValue) {
  using nlohmann::json;
  EXPECT_EQ(json_util::integer(json(-2147483648LL), "f", "k"), -2147483648LL);
  EXPECT_EQ(json_util::integer(json(2147483647), "f", "k"), 2147483647);
  for (const json& j : {json(2147483648LL), json(-2147483649LL), json(18446744073709551615ULL)})
    expect_input_error([&] { (void)json_util::integer(j, "f.json", "k"); }, "f.json",
                       "k: integer " + j.dump() + " is outside");
}

TEST(InputLimitsSequence, HugeProjectorAndFrameCountsAreRejectedByName) {
  // `patterns --width 200000 --height 200000` used to allocate until std::bad_alloc.
  SequenceSpec s;
  s.projector_width = 200000;
  s.projector_height = 200000;
  try {
    (void)make_frames(s);
    ADD_FAILURE() << "no InputError";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("sequence.projector_width: 200000 is outside 0..32768"),
              std::string::npos)
        << e.what();
  }
  s.projector_width = s.projector_height = 20000;  // sides allowed, 4e8 px in all is not
  EXPECT_THROW((void)make_frames(s), InputError);
  // Every parameter within its range, but 2 axes x 16 periods x 256 steps = 8192 frames.
  s.projector_width = s.projector_height = 64;
  s.family = "multi_frequency";
  s.axes = {Axis::X, Axis::Y};
  s.steps = limits::kMaxPhaseSteps;
  s.periods_px.assign(limits::kMaxPeriods, 8.0);
  try {
    (void)make_frames(s);
    ADD_FAILURE() << "no InputError";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("8192 frames, more than the limit of 4096"),
              std::string::npos)
        << e.what();
  }
  s.axes = {Axis::X, Axis::X};
  EXPECT_THROW((void)make_frames(s), InputError);  // an axis twice
}
