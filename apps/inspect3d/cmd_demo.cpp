// inspect3d demo: one command that shows the chain on the demo part: the virtual scanner renders
// a capture, the structured-light pipeline reconstructs it, and the cloud is checked against the
// simulator's ground truth.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <iostream>
#include <vector>

#include "commands.hpp"
#include "inspect3d/core/atomic_file.hpp"
#include "inspect3d/core/capture.hpp"
#include "inspect3d/core/image_io.hpp"
#include "inspect3d/core/ply.hpp"
#include "inspect3d/sl/reconstruct.hpp"
#include "simulate_run.hpp"

namespace inspect3d::cli {

namespace {

namespace fs = std::filesystem;

// |measured - true| per valid pixel, mm: the measured point and the true one both lie on the
// pixel-centre ray, so this is the range error.
std::vector<double> point_errors_mm(const PointCloud& cloud, const NpyArray& gt_xyz) {
  std::vector<double> e;
  for (size_t i = 0; i < cloud.size() && 3 * i + 2 < gt_xyz.data.size(); ++i) {
    if (!cloud.is_valid(i)) continue;
    const Eigen::Vector3d t(gt_xyz.data[3 * i], gt_xyz.data[3 * i + 1], gt_xyz.data[3 * i + 2]);
    if (t.allFinite()) e.push_back((cloud.positions[i].cast<double>() - t).norm());
  }
  return e;
}

double quantile(std::vector<double> v, double q) {
  if (v.empty()) return std::nan("");
  const auto k = static_cast<std::ptrdiff_t>(q * static_cast<double>(v.size() - 1));
  std::nth_element(v.begin(), v.begin() + k, v.end());
  return v[static_cast<size_t>(k)];
}

int reconstruct_demo(const fs::path& capture_dir, const fs::path& cloud_path,
                     const std::string& shown_cloud) {
  const Capture cap = load_capture(capture_dir);
  const auto start = std::chrono::steady_clock::now();
  const sl::ReconstructResult r = sl::reconstruct(cap, sl::ReconstructParams{});
  const double ms =
      std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
  if (!r.ok()) {
    std::cerr << "inspect3d demo: no valid points: " << r.status << "\n";
    return 1;
  }
  const PointCloud& cloud = r.cameras.front().cloud;
  write_ply(cloud_path, cloud, PlyEncoding::BinaryLittleEndian);
  std::cout << "reconstructed " << cloud.count_valid() << " points in " << std::lround(ms)
            << " ms (decode + triangulate, incl. camera rays) -> " << shown_cloud << "\n";
  const std::string& xyz = cap.manifest.cameras.front().ground_truth.xyz;
  if (xyz.empty()) return 0;
  const std::vector<double> e = point_errors_mm(cloud, read_npy(capture_dir / xyz));
  std::cout << "against the ground truth: median error " << std::lround(1e3 * quantile(e, 0.5))
            << " um, 95 % below " << std::lround(1e3 * quantile(e, 0.95)) << " um (" << e.size()
            << " points)\n";
  return 0;
}

// ./inspect3d-demo is one output directory (capture + cloud), written all or none: a folder of
// that name that inspect3d did not write is refused before anything is rendered.
int run_demo() {
  const std::string demo_dir = "inspect3d-demo";
  check_output_path(demo_dir, OutputKind::Directory);
  SimulateOptions o;
  o.scene = "end_cover_defect";  // end cover with a pasted paper patch and a dent (scenes.hpp)
  o.rig = "default";
  o.sequence = "gray_phase";
  std::cout << "inspect3d demo: scanning the end cover with a defect (scene '" << o.scene
            << "', default rig, '" << o.sequence << "' patterns)\n";
  int rc = 0;
  write_directory_atomically(demo_dir, [&](const fs::path& tmp) {
    o.out = (tmp / "capture").string();
    rc = run_simulation(o, demo_dir + "/capture");
    if (rc == 0) rc = reconstruct_demo(o.out, tmp / "cloud.ply", demo_dir + "/cloud.ply");
  });
  std::cout << "next: the frames are in " << demo_dir << "/capture/cam0/, the ground truth in "
            << demo_dir << "/capture/gt/; view " << demo_dir << "/cloud.ply in any PLY viewer\n";
  return rc;
}

}  // namespace

void add_demo_command(CLI::App& app, int& exit_code) {
  CLI::App* sub = app.add_subcommand(
      "demo",
      "Simulate a capture of an end cover with a defect (default rig, gray_phase) into "
      "./inspect3d-demo/capture, reconstruct it into ./inspect3d-demo/cloud.ply and compare the "
      "cloud with the ground truth (./inspect3d-demo is replaced only if inspect3d wrote it)");
  sub->callback([&exit_code] { exit_code = run_demo(); });
}

}  // namespace inspect3d::cli
