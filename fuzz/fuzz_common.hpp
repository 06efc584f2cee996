#pragma once
// Shared pieces of the fuzz targets (docs/fuzzing.md): a scratch file per process for readers that
// only take a path, the catch that lets only InputError pass, and checks of what the reader
// headers promise about the values they return. A broken promise aborts, so libFuzzer saves the
// input like any other crash.
#include <Eigen/Core>
#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "inspect3d/core/error.hpp"

namespace inspect3d {
struct PointCloud;
struct TriangleMesh;
}  // namespace inspect3d

namespace inspect3d::fuzz {

/// `name` inside this process's scratch directory inspect3d-fuzz-<pid> under
/// $INSPECT3D_FUZZ_TMPDIR, else $TMPDIR, else /dev/shm, else /tmp; created on first use and
/// removed when the process exits normally. libFuzzer runs every
/// input in one process, so one file per target is rewritten for each input.
[[nodiscard]] std::filesystem::path scratch_path(const std::string& name);

/// Writes the fuzz input to scratch_path(name), replacing the previous input; returns the path.
std::filesystem::path write_scratch(const std::string& name, const std::uint8_t* data, size_t size);

void report_input_error(const InputError& e);

/// True when $INSPECT3D_FUZZ_VERBOSE is set: the targets then print every InputError they catch
/// (to check that a seed is accepted, or to see why an input is rejected).
[[nodiscard]] bool verbose();

/// broken_promise when `e` is the InputError that io_detail::reader_boundary makes of another
/// exception (bad_alloc, length_error, ...) for `file`: the net caught what a check of the reader
/// should have, and its message names no field. $INSPECT3D_FUZZ_ALLOW_NET=1 accepts these.
void check_not_from_safety_net(const InputError& e, const std::filesystem::path& file);

/// Runs `read` on `file`. InputError is the documented answer to bad input and ends the input
/// quietly; every other exception escapes the fuzz target, terminates it and is a finding.
template <typename Read>
void ignoring_input_errors(const std::filesystem::path& file, Read&& read) {
  try {
    read();
  } catch (const InputError& e) {
    if (verbose()) report_input_error(e);
    check_not_from_safety_net(e, file);
  }
}

/// Prints "fuzz: broken promise: <what>" and aborts.
[[noreturn]] void broken_promise(const std::string& what);

/// point_cloud.hpp: width * height points, every optional array empty or one entry per point,
/// `valid` entries 0 or 1.
void check_cloud(const PointCloud& cloud);
/// Every triangle index in [0, vertex_count) (ply.hpp, mesh_io.hpp: out-of-range -> InputError).
void check_triangles(const std::vector<Eigen::Vector3i>& triangles, size_t vertex_count);
void check_mesh(const TriangleMesh& mesh);
/// Product of `dims`; broken_promise when it does not fit size_t (a reader accepted it).
[[nodiscard]] size_t checked_product(const std::vector<size_t>& dims, const std::string& what);

}  // namespace inspect3d::fuzz
