// The MAT v5 cube of the Kretzmann thermographic GUI (../shared/data/README.md §6a) and the
// read_thermogram dispatch.
#include <cmath>

#include "inspect3d/core/error.hpp"
#include "inspect3d/core/mat_file.hpp"
#include "inspect3d/thermo/thermogram_io.hpp"

namespace inspect3d::thermo {
namespace {

namespace fs = std::filesystem;

/// A real scalar variable (1 x 1 double), as the GUI stores its frame rate and frame count.
double mat_scalar(const MatFile& mat, const std::string& name) {
  const MatArray& a = mat.at(name);
  if (a.type != MatClass::Double || a.numel() != 1)
    throw input_error(mat.path, name, "expected a real scalar (1 x 1 double)");
  return a.doubles[0];
}

}  // namespace

Thermogram read_mat_thermogram(const fs::path& path) {
  const MatFile mat = read_mat_file(path, {"a", "c", "d"});
  const std::string where = path.string();
  const MatArray& a = mat.at("a");
  // MATLAB stores rows x cols x frames column-major. `f` and `g` (32 x 32) describe one tile of
  // the cube, not the cube (96 wide: three tiles side by side), so they are not checked here.
  if (a.type != MatClass::Double || a.dims.size() != 3)
    throw input_error(where, "a", "expected a rows x cols x frames double array");
  check_cube_size(static_cast<long long>(a.dims[1]), static_cast<long long>(a.dims[0]),
                  static_cast<long long>(a.dims[2]), where, "a (rows x cols x frames)");
  const double rate_hz = mat_scalar(mat, "c");
  if (!std::isfinite(rate_hz) || rate_hz <= 0.0)
    throw input_error(where, "c", "frame rate " + std::to_string(rate_hz) + " Hz is not > 0");
  const double frames = mat_scalar(mat, "d");
  if (frames != static_cast<double>(a.dims[2]))
    throw input_error(where, "d",
                      "frame count " + std::to_string(frames) + " differs from the " +
                          std::to_string(a.dims[2]) + " frames of `a`");
  Thermogram t;
  t.source = where;
  t.height = static_cast<int>(a.dims[0]);
  t.width = static_cast<int>(a.dims[1]);
  const int n = static_cast<int>(a.dims[2]);
  t.values.resize(t.frame_pixels() * n);
  for (int k = 0; k < n; ++k)
    for (int y = 0; y < t.height; ++y)
      for (int x = 0; x < t.width; ++x)
        t.frame(k)[static_cast<size_t>(y) * t.width + x] = static_cast<float>(a.doubles[a.index(
            static_cast<size_t>(y), static_cast<size_t>(x), static_cast<size_t>(k))]);
  for (int k = 0; k < n; ++k) t.times_s.push_back(k / rate_hz);
  // Heating is on for the whole record and the mean already rises at frame 0 (README §6a).
  t.excitation = {ExcitationKind::Step, 0.0, n / rate_hz};  // unit: K, the default
  validate(t, where);
  return t;
}

Thermogram read_thermogram(const fs::path& path) {
  std::error_code ec;
  if (fs::is_directory(path, ec)) return read_thermogram_dir(path);
  std::string ext = path.extension().string();
  for (char& c : ext) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  if (ext == ".mat") return read_mat_thermogram(path);
  if (ext == ".hdf5" || ext == ".h5") return read_pythermondt(path).thermogram;
  if (!fs::exists(path, ec)) throw input_error(path.string(), "", "no such file or directory");
  throw input_error(path.string(), "",
                    "not a thermogram (a directory with thermogram.json, .mat or .hdf5/.h5)");
}

}  // namespace inspect3d::thermo
