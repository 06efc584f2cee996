#include "inspect3d/core/data_dir.hpp"

#include <cstdlib>

#include "inspect3d/core/error.hpp"

namespace inspect3d {

namespace fs = std::filesystem;

fs::path data_dir(const fs::path& explicit_dir) {
  if (!explicit_dir.empty()) return explicit_dir;
  const char* env = std::getenv(kDataDirEnv);
  return env != nullptr ? fs::path(env) : fs::path();
}

fs::path data_file(const fs::path& relative, const std::string& field,
                   const fs::path& explicit_dir) {
  const fs::path dir = data_dir(explicit_dir);
  if (dir.empty())
    throw InputError(field + ": needs '" + relative.string() +
                     "' from the shared data folder, but none is set (set " + kDataDirEnv +
                     "=DIR, e.g. ../shared/data, or give the path explicitly)");
  const fs::path file = dir / relative;
  std::error_code ec;
  if (!fs::is_regular_file(file, ec))
    throw InputError(field + ": '" + file.string() + "' not found (shared data folder '" +
                     dir.string() + "' from " +
                     (explicit_dir.empty() ? std::string(kDataDirEnv) : std::string("the option")) +
                     ")");
  return file;
}

}  // namespace inspect3d
