// Board descriptions: object points and validation (no OpenCV aruco needed here).
#include <array>
#include <utility>

#include "calibration_board_internal.hpp"
#include "inspect3d/core/error.hpp"
#include "inspect3d/sl/calibration_corners.hpp"

namespace inspect3d::sl {

namespace {

// OpenCV 4.6 cv::aruco::PREDEFINED_DICTIONARY_NAME and their code counts (dictionary.hpp).
constexpr std::array<std::pair<const char*, int>, 21> kDictionaries{{
    {"DICT_4X4_50", 50},        {"DICT_4X4_100", 100},         {"DICT_4X4_250", 250},
    {"DICT_4X4_1000", 1000},    {"DICT_5X5_50", 50},           {"DICT_5X5_100", 100},
    {"DICT_5X5_250", 250},      {"DICT_5X5_1000", 1000},       {"DICT_6X6_50", 50},
    {"DICT_6X6_100", 100},      {"DICT_6X6_250", 250},         {"DICT_6X6_1000", 1000},
    {"DICT_7X7_50", 50},        {"DICT_7X7_100", 100},         {"DICT_7X7_250", 250},
    {"DICT_7X7_1000", 1000},    {"DICT_ARUCO_ORIGINAL", 1024}, {"DICT_APRILTAG_16h5", 30},
    {"DICT_APRILTAG_25h9", 35}, {"DICT_APRILTAG_36h10", 2320}, {"DICT_APRILTAG_36h11", 587},
}};

std::string dictionary_names() {
  std::string s;
  for (const auto& [name, size] : kDictionaries) s += (s.empty() ? "" : ", ") + std::string(name);
  return s;
}

std::string num(double v) {
  std::string s = std::to_string(v);
  s.erase(s.find_last_not_of('0') + 1);
  if (!s.empty() && s.back() == '.') s.pop_back();
  return s;
}

}  // namespace

std::optional<int> dictionary_size(const std::string& name) {
  for (const auto& [n, size] : kDictionaries)
    if (name == n) return size;
  return std::nullopt;
}

int detail::dictionary_index(const std::string& name) {
  for (size_t i = 0; i < kDictionaries.size(); ++i)
    if (name == kDictionaries[i].first) return static_cast<int>(i);
  return -1;
}

std::vector<Eigen::Vector3d> BoardSpec::object_points() const {
  std::vector<Eigen::Vector3d> pts;
  pts.reserve(static_cast<size_t>(corner_count()));
  for (int i = 0; i < corner_count(); ++i)
    pts.emplace_back(square_mm * (i % cols), square_mm * (i / cols), 0.0);
  return pts;
}

void validate_board(const BoardSpec& b, const std::string& where) {
  const std::string at = where + ": board.";
  if (b.cols < 2 || b.rows < 2)
    throw InputError(at + "cols/rows: " + std::to_string(b.cols) + " x " + std::to_string(b.rows) +
                     " inner corners, need >= 2 x 2");
  if (!(b.square_mm > 0.0)) throw InputError(at + "square_mm: " + num(b.square_mm) + ", need > 0");
  if (b.type != BoardType::Charuco) return;
  if (b.marker_mm < 0.0 || b.marker_side_mm() >= b.square_mm)
    throw InputError(at + "marker_mm: " + num(b.marker_mm) + " must be > 0 and < square_mm (" +
                     num(b.square_mm) + ")");
  const std::optional<int> size = dictionary_size(b.dictionary);
  if (!size)
    throw InputError(at + "dictionary: unknown '" + b.dictionary + "' (" + dictionary_names() +
                     ")");
  if (*size < b.marker_count())
    throw InputError(at + "dictionary: " + b.dictionary + " has " + std::to_string(*size) +
                     " markers, the board needs " + std::to_string(b.marker_count()));
}

}  // namespace inspect3d::sl
