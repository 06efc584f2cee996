#include "data_paths.hpp"

#include <cstdlib>

#include "inspect3d/core/error.hpp"

namespace inspect3d::cli {

namespace fs = std::filesystem;

namespace {

// The executable's folder and every folder above it, nearest first.
std::vector<fs::path> ancestors_of(const fs::path& executable) {
  std::vector<fs::path> out;
  if (executable.empty()) return out;
  fs::path dir = fs::absolute(executable).lexically_normal().parent_path();
  while (true) {
    out.push_back(dir);
    if (dir == dir.root_path() || dir.parent_path() == dir) break;
    dir = dir.parent_path();
  }
  return out;
}

bool is_dir(const fs::path& p) {
  std::error_code ec;
  return fs::is_directory(p, ec);
}

std::string list(const std::vector<fs::path>& dirs) {
  std::string s;
  for (const auto& d : dirs) s += (s.empty() ? "" : ", ") + d.string();
  return s;
}

const std::string kHowToSet = std::string("give --data DIR or set ") + kDataDirEnv +
                              "=DIR (the folder holding meshes/ and structured-light/, e.g. "
                              "shared/data beside the checkout)";

}  // namespace

DataFolder find_data_folder(const std::string& flag, const char* env, const fs::path& executable) {
  if (!flag.empty()) return {flag, "--data", {}};
  if (env != nullptr && *env != '\0') return {env, kDataDirEnv, {}};
  DataFolder d;
  d.searched = ancestors_of(executable);
  for (const fs::path& a : d.searched)
    if (is_dir(a / "shared" / "data")) {
      d.dir = a / "shared" / "data";
      d.source = "found above the executable " + executable.string();
      return d;
    }
  return d;
}

fs::path current_executable() {
  std::error_code ec;
  fs::path p = fs::read_symlink("/proc/self/exe", ec);
  return ec ? fs::path() : p;
}

DataFolder data_folder_for(const std::string& flag) {
  return find_data_folder(flag, std::getenv(kDataDirEnv), current_executable());
}

fs::path data_file(const DataFolder& data, const fs::path& relative, const std::string& who) {
  if (data.dir.empty())
    throw InputError(who + ": needs '" + relative.string() +
                     "' from the shared data folder, but none was found (no --data, no " +
                     kDataDirEnv + ", no shared/data in " + list(data.searched) + "); " +
                     kHowToSet);
  const fs::path file = data.dir / relative;
  std::error_code ec;
  if (!fs::is_regular_file(file, ec))
    throw InputError(who + ": '" + file.string() + "' not found (shared data folder '" +
                     data.dir.string() + "' from " + data.source + "); " + kHowToSet);
  return file;
}

fs::path real_capture_dir(const DataFolder& data, const fs::path& executable,
                          const std::string& set, const std::string& who) {
  const fs::path probe = fs::path("data") / "real" / set / "manifest.json";
  std::vector<fs::path> searched = ancestors_of(executable);
  // The manifests point at ../../../../shared/data: a checkout beside the shared folder works.
  if (!data.dir.empty()) {
    fs::path shared_data = fs::absolute(data.dir).lexically_normal();
    if (shared_data.filename().empty()) shared_data = shared_data.parent_path();  // "data/"
    const fs::path workspace = shared_data.parent_path().parent_path();
    std::error_code ec;
    for (const auto& e : fs::directory_iterator(workspace, ec))
      if (e.is_directory(ec)) searched.push_back(e.path());
  }
  for (const fs::path& base : searched)
    if (fs::exists(base / probe)) return (base / probe).parent_path();
  throw InputError(who + ": cannot find the repository's " + probe.string() + " in " +
                   list(searched) +
                   " (the checkout above the executable, or one beside the shared data folder)");
}

}  // namespace inspect3d::cli
