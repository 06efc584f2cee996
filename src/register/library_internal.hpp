#pragma once
// Internals of the standard library's files (docs/library-format.md).
#include <cstdio>
#include <filesystem>
#include <string>

#include "inspect3d/register/features.hpp"

namespace inspect3d::reg::library_detail {

/// File stem of keyframe `index` (its position in the library): "keyframe_000".
inline std::string keyframe_stem(size_t index) {
  char name[32];
  std::snprintf(name, sizeof name, "keyframe_%03zu", index);
  return name;
}

/// Writes one feature file (keyframe_NNN_orb.feat / _sift.feat), atomically.
void write_features(const std::filesystem::path& path, const ViewFeatures& f);
/// Reads one; InputError naming the file and the header field on anything malformed, or when
/// the stored type is not `expected`.
[[nodiscard]] ViewFeatures read_features(const std::filesystem::path& path, FeatureType expected);

}  // namespace inspect3d::reg::library_detail
