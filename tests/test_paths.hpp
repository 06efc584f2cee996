#pragma once
// Where the tests find the CLI, the source tree and the shared data: computed when a test runs,
// not compiled in, so test objects are identical in every checkout and ccache reuses them across
// clones (CI's among them). Force-included into every test program (tests/CMakeLists.txt).
//   INSPECT3D_CLI          <build>/inspect3d, <build> being the folder above tests/ that holds
//                          the running test program
//   INSPECT3D_SOURCE_DIR   CMAKE_HOME_DIRECTORY of <build>/CMakeCache.txt
//   INSPECT3D_SHARED_DATA  $INSPECT3D_TEST_SHARED_DATA, else <source>/../shared/data
// Each is a const char* (as the string literals they replace were).
#include <filesystem>
#include <fstream>
#include <string>

namespace inspect3d::test_paths {

inline std::filesystem::path build_dir() {
  return std::filesystem::read_symlink("/proc/self/exe").parent_path().parent_path();
}

inline std::string cache_value(const std::string& key) {
  std::ifstream in(build_dir() / "CMakeCache.txt");
  for (std::string line; std::getline(in, line);)
    if (line.rfind(key + ":", 0) == 0) return line.substr(line.find('=') + 1);
  return {};
}

inline const char* cli() {
  static const std::string path = (build_dir() / "inspect3d").string();
  return path.c_str();
}

inline const char* source_dir() {
  static const std::string path = cache_value("CMAKE_HOME_DIRECTORY");
  return path.c_str();
}

inline const char* shared_data() {
  static const std::string path = [] {
    const char* env = std::getenv("INSPECT3D_TEST_SHARED_DATA");
    if (env != nullptr && *env != '\0') return std::string(env);
    return std::filesystem::weakly_canonical(std::filesystem::path(source_dir()) / ".." / "shared" /
                                             "data")
        .string();
  }();
  return path.c_str();
}

}  // namespace inspect3d::test_paths

#define INSPECT3D_CLI (::inspect3d::test_paths::cli())
#define INSPECT3D_SOURCE_DIR (::inspect3d::test_paths::source_dir())
#define INSPECT3D_SHARED_DATA (::inspect3d::test_paths::shared_data())
