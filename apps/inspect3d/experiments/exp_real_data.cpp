#include "exp_real_data.hpp"

namespace inspect3d::cli::exp {

namespace fs = std::filesystem;

fs::path real_capture_dir(const ExperimentOptions& o, const std::string& set) {
  return cli::real_capture_dir(o.data, o.executable, set, "experiment");
}

}  // namespace inspect3d::cli::exp
