#pragma once
// Board helpers shared by the sl calibration sources (private to the module).
#include <string>

namespace inspect3d::sl::detail {

/// Index of a dictionary name in OpenCV's cv::aruco::PREDEFINED_DICTIONARY_NAME, -1 if unknown.
int dictionary_index(const std::string& name);

}  // namespace inspect3d::sl::detail
