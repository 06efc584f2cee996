// Regression tests for the reader reproducers of issue 7 (found by libFuzzer + ASan/UBSan; the
// files are copies of ../shared/repros/, kept in tests/data/repros/ under the same names). Each
// must give an InputError naming the file and the field, or, where the file is valid, a clean
// read: never a crash, UB (this program runs under -fsanitize=address,undefined in CI) or an
// allocation beyond what the file can hold.
#include <gtest/gtest.h>

#include <filesystem>
#include <nlohmann/json.hpp>

#include "core/io_test_util.hpp"
#include "inspect3d/core/capture.hpp"
#include "inspect3d/core/image_io.hpp"
#include "inspect3d/core/json_util.hpp"
#include "inspect3d/core/mat_file.hpp"
#include "inspect3d/core/mesh_io.hpp"
#include "inspect3d/core/pattern.hpp"
#include "inspect3d/core/ply.hpp"

using namespace inspect3d;
namespace fs = std::filesystem;
using inspect3d::test::expect_input_error;

namespace {

fs::path repro(const std::string& name) {
  return fs::path(INSPECT3D_SOURCE_DIR) / "tests" / "data" / "repros" / name;
}

void expect_manifest_error(const std::string& name, const std::string& needle) {
  const fs::path p = repro(name);
  expect_input_error([&] { (void)manifest_from_json(json_util::load_file(p), p.string()); }, p,
                     needle);
}

void expect_sequence_error(const std::string& name, const std::string& needle) {
  const fs::path p = repro(name);
  expect_input_error(
      [&] { (void)sequence_from_json(json_util::load_file(p).at("sequence"), p.string()); }, p,
      needle);
}

}  // namespace

// --- PLY -----------------------------------------------------------------------------------

TEST(Repros, PlyBinaryElementWithoutPropertiesIsRejected) {
  // Was SIGFPE: the record stride of a property-less element is 0 and the block size divides
  // by it (ply_read.cpp:205).
  const fs::path p = repro("ply-div-by-zero-binary-element-without-properties.ply");
  expect_input_error([&] { (void)read_ply(p); }, p, "element 'face' (count 0) has no properties");
  expect_input_error([&] { (void)read_mesh(p); }, p, "line 3");
}

TEST(Repros, PlyPropertylessFaceCountIsRejectedBeforeAllocating) {
  // Was a 48 GB reserve from 56 bytes: elements without properties escaped the size check.
  const fs::path p = repro("ply-oom-face-count-without-properties.ply");
  expect_input_error([&] { (void)read_ply(p); }, p, "element 'face' (count 4000000000)");
}

TEST(Repros, PlyEmptyVertexElementReadsAsAnEmptyCloud) {
  // `element vertex 0` with x, y, z is a valid empty cloud; it used to form a reference to the
  // first element of an empty vector (UBSan: null reference, ply_read.cpp:131).
  const fs::path p = repro("ply-ubsan-null-reference-empty-vertex-element.ply");
  const PlyContents ply = read_ply(p);
  EXPECT_EQ(ply.cloud.size(), 0u);
  EXPECT_TRUE(ply.triangles.empty());
  EXPECT_TRUE(read_mesh(p).vertices.empty());
}

// --- Capture manifest and sequence parameters ----------------------------------------------

TEST(Repros, ManifestStepsOf2e9AreRejectedByName) {
  expect_manifest_error("manifest-oom-steps-2e9.json",
                        "sequence.steps: 2000000000 is outside 3..256");
}

TEST(Repros, ManifestGrayBitsOf1e9AreRejectedByName) {
  expect_manifest_error("manifest-oom-gray-bits-1e9.json",
                        "sequence.gray_bits: 1000000000 is outside 0..30");
}

TEST(Repros, ManifestStripWidthOf2e9IsRejectedByName) {
  expect_manifest_error("manifest-oom-strip-width-2e9.json",
                        "sequence.strip_width_px: 2000000000 is outside 2..256");
}

TEST(Repros, ManifestDenormalStripeIsRejectedByName) {
  // Was an out-of-range double -> int conversion of the Gray word count (UBSan).
  expect_manifest_error("manifest-ubsan-float-cast-stripe-denormal.json",
                        "sequence.stripe_px: 1e-320 must be finite and >= ");
}

TEST(Repros, SequenceDenormalStripeIsRejectedByName) {
  expect_sequence_error("sequence-ubsan-float-cast-stripe-denormal.json",
                        "sequence.stripe_px: 1e-320");
  // The same spec built in code: make_frames refuses it, and gray_bit_count stays defined.
  SequenceSpec s;
  s.family = "gray_code";
  s.projector_width = 16;
  s.projector_height = 8;
  s.stripe_px = 1e-320;
  EXPECT_THROW((void)make_frames(s), InputError);
  EXPECT_EQ(gray_bit_count(s, Axis::X), 30);  // capped at kMaxGrayBits, no UB
}

TEST(Repros, SequenceGrayBits70IsRejectedByName) {
  // Was a shift by 69 in FrameSpec::value (UBSan), and 142 frames with bits 64-69 equal to 0-5.
  expect_sequence_error("sequence-ubsan-shift-gray-bits-70.json",
                        "sequence.gray_bits: 70 is outside 0..30");
  // A frame that states such a bit is black everywhere instead of undefined.
  FrameSpec f;
  f.kind = FrameSpec::Kind::GrayBit;
  f.bit = 69;
  EXPECT_EQ(f.value(12345.0), 0.0);
  f.bit = 1;  // u = 2 -> word 2 -> gray 3 -> bit 1 set
  EXPECT_EQ(f.value(2.0), 1.0);
}

// --- MAT v5 ----------------------------------------------------------------------------------

TEST(Repros, MatUint8DimsWhoseByteCountWrapsAreRejected) {
  // dims 2^30 x 2^30 x 2 with 8-byte storage: 2^64 bytes wrapped to 0 and 2^61 bytes were
  // allocated for the values.
  const fs::path p = repro("mat-oom-uint8-dims-product-wraps.mat");
  expect_input_error([&] { (void)read_mat_file(p); }, p,
                     "real part: 0 bytes for 2305843009213693952");
}

TEST(Repros, MatDoubleDimsWhoseByteCountWrapsAreRejected) {
  // Same dims for a double array: std::length_error escaped instead of InputError.
  const fs::path p = repro("mat-length-error-double-dims-product-wraps.mat");
  expect_input_error([&] { (void)read_mat_file(p); }, p,
                     "real part: 0 bytes for 2305843009213693952");
}

TEST(Repros, MatDimsWhoseProductWrapsToZeroAreRejected) {
  // 65536^4 = 2^64 wrapped to 0 and was accepted as an empty array.
  const fs::path p = repro("mat-dims-product-wraps-to-zero.mat");
  expect_input_error([&] { (void)read_mat_file(p); }, p,
                     "dimensions: 65536 x 65536 x 65536 x 65536: the element count overflows");
}

// --- .npy ------------------------------------------------------------------------------------

TEST(Repros, NpyNonNumericDimensionIsRejected) {
  const fs::path p = repro("npy-invalid-argument-stoul.npy");  // was std::invalid_argument
  expect_input_error([&] { (void)read_npy(p); }, p, "shape: dimension 'x' is not");
}

TEST(Repros, NpyDimensionBeyond64BitsIsRejected) {
  const fs::path p = repro("npy-out-of-range-stoul.npy");  // was std::out_of_range
  expect_input_error([&] { (void)read_npy(p); }, p, "fits 64 bits");
}

TEST(Repros, NpyByteCountThatWrapsIsRejected) {
  // 2^62 floats: count * 4 wrapped to 0 (std::length_error on resize).
  const fs::path p = repro("npy-length-error-count-times-4-wraps.npy");
  expect_input_error([&] { (void)read_npy(p); }, p,
                     "shape: (4611686018427387904) of float32 does not match the 0 data bytes");
}

TEST(Repros, NpyShapeProductThatWrapsToZeroIsRejected) {
  const fs::path p = repro("npy-shape-product-wraps-to-zero.npy");
  expect_input_error([&] { (void)read_npy(p); }, p, "shape: (4294967296, 4294967296)");
}

TEST(Repros, NpyNegativeDimensionsAreRejected) {
  // (-1, -1) parsed as 2^64-1 each, whose product 1 matched the 4 data bytes.
  const fs::path p = repro("npy-negative-dims-accepted.npy");
  expect_input_error([&] { (void)read_npy(p); }, p, "shape: dimension '-1' is not");
}

TEST(Repros, NpyEmptyArrayReadsCleanly) {
  // Shape (0, 4) is a valid empty array; memcpy was called with a null destination (UBSan).
  const NpyArray a = read_npy(repro("npy-ubsan-memcpy-null-empty-array.npy"));
  EXPECT_EQ(a.shape, (std::vector<size_t>{0, 4}));
  EXPECT_TRUE(a.data.empty());
}
