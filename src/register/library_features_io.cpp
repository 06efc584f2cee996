// Cached keyframe features as small binary files (docs/library-format.md, "Feature files"):
// a 32-byte header, then structure-of-arrays blocks, all little-endian, so descriptors and
// positions round-trip bit for bit.
#include <bit>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <fstream>
#include <limits>

#include "inspect3d/core/atomic_file.hpp"
#include "inspect3d/core/error.hpp"
#include "library_internal.hpp"

namespace inspect3d::reg::library_detail {
namespace {

static_assert(std::endian::native == std::endian::little,
              "feature files are little-endian and written in host order");

constexpr char kMagic[8] = {'I', '3', 'D', 'F', 'E', 'A', 'T', '1'};
constexpr size_t kHeaderBytes = 32;
constexpr std::uint32_t kMaxDescriptorCols = 4096;

struct Header {
  std::uint32_t type = 0;  ///< 0 ORB, 1 SIFT
  std::uint32_t count = 0;
  std::int32_t detected = 0;
  std::uint32_t cols = 0;  ///< descriptor elements per keypoint
  std::uint32_t elem = 0;  ///< bytes per descriptor element: 1 (uint8) or 4 (float32)
};

template <typename T>
void put(std::string& out, const T& v) {
  out.append(reinterpret_cast<const char*>(&v), sizeof(T));
}

template <typename T>
T get(const std::string& bytes, size_t& pos) {
  T v;
  std::memcpy(&v, bytes.data() + pos, sizeof(T));
  pos += sizeof(T);
  return v;
}

std::string read_bytes(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw input_error(path.string(), "(file)", "missing or unreadable");
  std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  if (in.bad()) throw input_error(path.string(), "(file)", "read failed");
  return bytes;
}

Header parse_header(const std::string& bytes, const std::string& where) {
  if (bytes.size() < kHeaderBytes || std::memcmp(bytes.data(), kMagic, 8) != 0)
    throw input_error(where, "header", "not an inspect3d feature file (magic I3DFEAT1)");
  size_t pos = 8;
  Header h;
  h.type = get<std::uint32_t>(bytes, pos);
  h.count = get<std::uint32_t>(bytes, pos);
  h.detected = get<std::int32_t>(bytes, pos);
  h.cols = get<std::uint32_t>(bytes, pos);
  h.elem = get<std::uint32_t>(bytes, pos);
  if (h.type > 1)
    throw input_error(where, "header.type", std::to_string(h.type) + " (0 ORB, 1 SIFT)");
  if (h.elem != 1 && !(h.type == 1 && h.elem == 4))
    throw input_error(where, "header.descriptor_element_bytes",
                      std::to_string(h.elem) + ", expected 1 (uint8) or, for SIFT, 4 (float32)");
  if (h.cols == 0 || h.cols > kMaxDescriptorCols)
    throw input_error(where, "header.descriptor_cols",
                      std::to_string(h.cols) + " outside 1.." + std::to_string(kMaxDescriptorCols));
  if (h.detected < 0 || static_cast<std::uint32_t>(h.detected) < h.count)
    throw input_error(where, "header.detected", std::to_string(h.detected) + " < count");
  // Both factors are bounded by 32 bits: the product fits 64 bits without overflow.
  const std::uint64_t per_point = 6 * sizeof(double) + std::uint64_t{h.cols} * h.elem;
  if (bytes.size() - kHeaderBytes != per_point * h.count)
    throw input_error(where, "header.count",
                      std::to_string(h.count) + " keypoints need " +
                          std::to_string(per_point * h.count) + " data bytes, file has " +
                          std::to_string(bytes.size() - kHeaderBytes));
  return h;
}

// OpenCV's SIFT descriptors are floats holding integers 0..255 (saturate_cast<uchar> before
// storing): then one byte each is exact and the file 4x smaller; anything else stays float32.
bool bytes_are_exact(const cv::Mat& d) {
  if (d.type() != CV_32F) return false;
  const float* v = d.ptr<float>();
  for (size_t i = 0; i < d.total(); ++i)
    if (!(v[i] >= 0.0f && v[i] <= 255.0f && v[i] == std::floor(v[i]))) return false;
  return true;
}

}  // namespace

void write_features(const std::filesystem::path& path, const ViewFeatures& f) {
  const bool orb = f.type == FeatureType::Orb;
  const int want_type = orb ? CV_8U : CV_32F;
  const size_t n = f.size();
  if (f.p_in_cloud.size() != n || f.sigma_mm.size() != n ||
      static_cast<size_t>(f.descriptors.rows) != n ||
      (n > 0 && (f.descriptors.type() != want_type || !f.descriptors.isContinuous())))
    throw input_error(path.string(), "features", "inconsistent feature arrays");
  if (n > std::numeric_limits<std::uint32_t>::max())
    throw input_error(path.string(), "count", "too many keypoints");
  const std::uint32_t cols =
      n > 0 ? static_cast<std::uint32_t>(f.descriptors.cols) : (orb ? 32 : 128);
  std::string out(kMagic, 8);
  put(out, std::uint32_t{orb ? 0u : 1u});
  put(out, static_cast<std::uint32_t>(n));
  put(out, static_cast<std::int32_t>(std::max<size_t>(static_cast<size_t>(f.detected), n)));
  put(out, cols);
  const bool as_bytes = orb || n == 0 || bytes_are_exact(f.descriptors);
  put(out, std::uint32_t{as_bytes ? 1u : 4u});
  put(out, std::uint32_t{0});  // reserved
  for (const auto& uv : f.uv) put(out, uv.x()), put(out, uv.y());
  for (const auto& p : f.p_in_cloud) put(out, p.x()), put(out, p.y()), put(out, p.z());
  for (double s : f.sigma_mm) put(out, s);
  if (n > 0 && (orb || !as_bytes)) {
    out.append(reinterpret_cast<const char*>(f.descriptors.data),
               f.descriptors.total() * f.descriptors.elemSize());
  } else if (n > 0) {
    const float* v = f.descriptors.ptr<float>();
    for (size_t i = 0; i < f.descriptors.total(); ++i)
      out.push_back(static_cast<char>(static_cast<std::uint8_t>(v[i])));
  }
  write_atomically(path, [&](const std::filesystem::path& tmp) {
    std::ofstream o(tmp, std::ios::binary);
    o.write(out.data(), static_cast<std::streamsize>(out.size()));
    if (!o) throw input_error(tmp.string(), "(file)", "write failed");
  });
}

ViewFeatures read_features(const std::filesystem::path& path, FeatureType expected) {
  const std::string where = path.string();
  const std::string bytes = read_bytes(path);
  const Header h = parse_header(bytes, where);
  const FeatureType type = h.type == 0 ? FeatureType::Orb : FeatureType::Sift;
  if (type != expected)
    throw input_error(where, "header.type",
                      expected == FeatureType::Orb ? "expected ORB" : "expected SIFT");
  ViewFeatures f;
  f.type = type;
  f.detected = h.detected;
  f.uv.resize(h.count);
  f.p_in_cloud.resize(h.count);
  f.sigma_mm.resize(h.count);
  size_t pos = kHeaderBytes;
  for (auto& uv : f.uv) uv.x() = get<double>(bytes, pos), uv.y() = get<double>(bytes, pos);
  for (auto& p : f.p_in_cloud)
    p.x() = get<double>(bytes, pos), p.y() = get<double>(bytes, pos),
    p.z() = get<double>(bytes, pos);
  for (double& s : f.sigma_mm) s = get<double>(bytes, pos);
  for (size_t i = 0; i < h.count; ++i) {
    if (!f.uv[i].allFinite() || !f.p_in_cloud[i].allFinite() || !(f.sigma_mm[i] >= 0))
      throw input_error(where, "keypoint[" + std::to_string(i) + "]",
                        "non-finite uv, point or sigma");
  }
  const cv::Mat stored(static_cast<int>(h.count), static_cast<int>(h.cols),
                       h.elem == 1 ? CV_8U : CV_32F, const_cast<char*>(bytes.data() + pos));
  if (h.count == 0)
    f.descriptors = cv::Mat(0, static_cast<int>(h.cols), type == FeatureType::Orb ? CV_8U : CV_32F);
  else if (type == FeatureType::Orb || h.elem == 4)
    f.descriptors = stored.clone();
  else
    stored.convertTo(f.descriptors, CV_32F);  // SIFT stored as bytes: exact integers 0..255
  return f;
}

}  // namespace inspect3d::reg::library_detail
