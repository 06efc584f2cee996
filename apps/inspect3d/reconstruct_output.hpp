#pragma once
// What `inspect3d reconstruct` writes and prints: the output cloud (normals from each camera's
// grid, cameras merged), and the --json summary.
#include <nlohmann/json.hpp>
#include <string>

#include "inspect3d/core/capture.hpp"
#include "inspect3d/core/point_cloud.hpp"
#include "inspect3d/sl/reconstruct.hpp"

namespace inspect3d::cli {

/// Fills every produced camera cloud's normals (cloud/normals.hpp: PCA over a 5x5 pixel window
/// of the organized grid, or 16 nearest neighbours for the unorganized camera-pair clouds),
/// oriented towards the (reference) camera's centre in the cloud's frame. Adds "curvature".
void add_normals(sl::ReconstructResult& r, const Rig& rig, sl::CloudFrame frame);

/// One camera: its organized grid (or only its valid points with `valid_only`). Several cameras
/// (world frame): their valid points concatenated, with a "camera" field (index in r.cameras).
[[nodiscard]] PointCloud output_cloud(const sl::ReconstructResult& r, bool valid_only);

/// Wall-clock milliseconds of the stages of one reconstruct run.
struct ReconstructTimings {
  double load_ms = 0, reconstruct_ms = 0, normals_ms = 0, write_ms = 0, total_ms = 0;
};

/// The --json summary: status ("ok" or "no valid points: reason"), output path (null when nothing
/// was written) and format, points written, valid_fraction (valid points of the camera clouds
/// over the pixels of their (reference) cameras), per-camera counts and the timings.
[[nodiscard]] nlohmann::json reconstruct_summary(const sl::ReconstructResult& r, const Rig& rig,
                                                 const PointCloud* written,
                                                 const std::string& output,
                                                 const ReconstructTimings& t);

}  // namespace inspect3d::cli
