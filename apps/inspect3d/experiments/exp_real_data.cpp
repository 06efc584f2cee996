#include "exp_real_data.hpp"

#include "inspect3d/core/error.hpp"

namespace inspect3d::cli::exp {

namespace fs = std::filesystem;

fs::path real_capture_dir(const ExperimentOptions& o, const std::string& set) {
  const fs::path probe = fs::path("data/real") / set / "manifest.json";
  for (const fs::path& base : {fs::path("."), fs::path(".."), fs::path("../..")})
    if (fs::exists(base / probe)) return (base / probe).parent_path();
  const fs::path workspace = fs::absolute(fs::path(o.shared_data) / "../..");
  if (fs::is_directory(workspace))
    for (const auto& e : fs::directory_iterator(workspace))
      if (fs::exists(e.path() / probe)) return (e.path() / probe).parent_path();
  throw InputError("cannot find the repo's " + probe.string() +
                   " (run from the repo root or a build directory in it)");
}

}  // namespace inspect3d::cli::exp
