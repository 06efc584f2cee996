#pragma once
// Where inspect3d finds the shared data (real captures, the Stanford bunny): only where it is told.
// A folder that happens to lie next to the working directory is never picked up by itself, so
// a result cannot depend on what lies around the place a program runs.
#include <filesystem>
#include <string>

namespace inspect3d {

/// The environment variable naming the shared data folder (e.g. INSPECT3D_DATA=../shared/data).
inline constexpr const char* kDataDirEnv = "INSPECT3D_DATA";

/// `explicit_dir` when given, else the value of INSPECT3D_DATA, else empty (not configured).
[[nodiscard]] std::filesystem::path data_dir(const std::filesystem::path& explicit_dir = {});

/// `relative` inside data_dir(explicit_dir). InputError naming `field`, the file and how to set
/// the folder when none is configured or the file is not there.
[[nodiscard]] std::filesystem::path data_file(const std::filesystem::path& relative,
                                              const std::string& field,
                                              const std::filesystem::path& explicit_dir = {});

}  // namespace inspect3d
