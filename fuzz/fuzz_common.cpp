#include "fuzz_common.hpp"

#include <signal.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstdlib>
#include <string_view>
#include <system_error>

#include "inspect3d/core/mesh.hpp"
#include "inspect3d/core/point_cloud.hpp"

namespace inspect3d::fuzz {

namespace fs = std::filesystem;

namespace {

// Memory-backed when possible: on ext4, rewriting a truncated file forces its blocks out on
// close (auto_da_alloc), which held the targets to ~250 executions/s in /tmp.
fs::path scratch_parent() {
  for (const char* var : {"INSPECT3D_FUZZ_TMPDIR", "TMPDIR"}) {
    const char* dir = std::getenv(var);
    if (dir && *dir) return dir;
  }
  if (::access("/dev/shm", W_OK | X_OK) == 0) return "/dev/shm";
  return "/tmp";
}

constexpr std::string_view kScratchPrefix = "inspect3d-fuzz-";

// A crashed target (every finding, and every step of -minimize_crash) cannot remove its scratch
// directory; the next target removes those whose process no longer exists.
void remove_stale_scratch_dirs(const fs::path& parent) {
  std::error_code ec;
  for (const auto& entry : fs::directory_iterator(parent, ec)) {
    const std::string name = entry.path().filename().string();
    if (!name.starts_with(kScratchPrefix)) continue;
    const std::string pid = name.substr(kScratchPrefix.size());
    if (pid.empty() || pid.size() > 9 || pid.find_first_not_of("0123456789") != std::string::npos)
      continue;
    if (::kill(static_cast<pid_t>(std::stol(pid)), 0) == -1 && errno == ESRCH)
      fs::remove_all(entry.path(), ec);
  }
}

// Removes the scratch directory at normal exit.
struct ScratchDir {
  fs::path dir;
  ScratchDir() {
    const fs::path parent = scratch_parent();
    remove_stale_scratch_dirs(parent);
    dir = parent / (std::string(kScratchPrefix) + std::to_string(::getpid()));
    fs::create_directories(dir);
  }
  ~ScratchDir() {
    std::error_code ec;
    fs::remove_all(dir, ec);
  }
};

}  // namespace

fs::path scratch_path(const std::string& name) {
  static const ScratchDir scratch;
  return scratch.dir / name;
}

fs::path write_scratch(const std::string& name, const std::uint8_t* data, size_t size) {
  const fs::path path = scratch_path(name);
  ::unlink(path.c_str());  // a fresh file, not a truncated one (see scratch_parent)
  std::FILE* f = std::fopen(path.c_str(), "wb");
  if (!f || (size > 0 && std::fwrite(data, 1, size, f) != size) || std::fclose(f) != 0) {
    std::perror(path.c_str());  // the harness itself failed: not a finding of the reader
    std::_Exit(3);
  }
  return path;
}

bool verbose() {
  static const bool on = std::getenv("INSPECT3D_FUZZ_VERBOSE") != nullptr;
  return on;
}

void report_input_error(const InputError& e) { std::fprintf(stderr, "InputError: %s\n", e.what()); }

void check_not_from_safety_net(const InputError& e, const fs::path& file) {
  // The two messages of io_detail::reader_boundary (src/core/io_detail.hpp), which start with
  // the file name; other messages may quote the input, which can contain the same words.
  static const bool allowed = std::getenv("INSPECT3D_FUZZ_ALLOW_NET") != nullptr;
  const std::string what = e.what(), name = file.string();
  if (!allowed && (what.starts_with(name + ": cannot read: ") ||
                   what == name + ": out of memory while reading the file"))
    broken_promise("reader_boundary turned another exception into InputError: " + what);
}

void broken_promise(const std::string& what) {
  std::fprintf(stderr, "fuzz: broken promise: %s\n", what.c_str());
  std::abort();
}

void check_cloud(const PointCloud& cloud) {
  const size_t n = cloud.size();
  if (cloud.width < 0 || cloud.height < 1 ||
      static_cast<size_t>(cloud.width) * static_cast<size_t>(cloud.height) != n)
    broken_promise("cloud of " + std::to_string(n) + " points has grid " +
                   std::to_string(cloud.width) + "x" + std::to_string(cloud.height));
  auto check_size = [n](size_t size, const std::string& array) {
    if (size != 0 && size != n)
      broken_promise("cloud of " + std::to_string(n) + " points has " + std::to_string(size) + " " +
                     array);
  };
  check_size(cloud.normals.size(), "normals");
  check_size(cloud.colors.size(), "colors");
  check_size(cloud.valid.size(), "valid flags");
  for (std::uint8_t v : cloud.valid)
    if (v > 1) broken_promise("valid flag " + std::to_string(v));
  for (const auto& field : cloud.scalars)
    if (field.values.size() != n)
      broken_promise("scalar field '" + field.name + "' has " +
                     std::to_string(field.values.size()) + " values for " + std::to_string(n) +
                     " points");
}

void check_triangles(const std::vector<Eigen::Vector3i>& triangles, size_t vertex_count) {
  for (size_t f = 0; f < triangles.size(); ++f)
    for (int c = 0; c < 3; ++c) {
      const int idx = triangles[f][c];
      if (idx < 0 || static_cast<size_t>(idx) >= vertex_count)
        broken_promise("triangle " + std::to_string(f) + " index " + std::to_string(idx) +
                       " outside " + std::to_string(vertex_count) + " vertices");
    }
}

void check_mesh(const TriangleMesh& mesh) { check_triangles(mesh.triangles, mesh.vertices.size()); }

size_t checked_product(const std::vector<size_t>& dims, const std::string& what) {
  size_t product = 1;
  for (size_t d : dims)
    if (__builtin_mul_overflow(product, d, &product))
      broken_promise(what + ": dimension product overflows size_t");
  return product;
}

}  // namespace inspect3d::fuzz
