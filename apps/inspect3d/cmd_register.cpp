// inspect3d register SOURCE TARGET: aligns two views or clouds and says whether to trust it.
#include <iostream>
#include <nlohmann/json.hpp>
#include <numbers>

#include "commands.hpp"
#include "flag_checks.hpp"
#include "inspect3d/core/atomic_file.hpp"
#include "inspect3d/core/error.hpp"
#include "inspect3d/core/json_util.hpp"
#include "inspect3d/register/pairwise.hpp"

namespace inspect3d::cli {
namespace {

using nlohmann::json;

struct RegisterOptions {
  std::string source, target, init, out = "registration.json";
  std::string coarse = "auto", method = "point-to-plane", kernel = "none";
  double scale = 1.0;
  bool photometric = true;
  int max_iterations = reg::IcpParams{}.max_iterations;
  size_t max_source_points = reg::default_pairwise_icp().max_source_points;
  std::vector<double> schedule = reg::IcpParams{}.max_distance_schedule_mm;
};

reg::IcpMethod method_from(const std::string& s) {
  if (s == "point-to-point") return reg::IcpMethod::PointToPoint;
  if (s == "point-to-plane") return reg::IcpMethod::PointToPlane;
  return reg::IcpMethod::Gicp;
}

reg::RobustKernel kernel_from(const std::string& s) {
  if (s == "huber") return reg::RobustKernel::Huber;
  if (s == "tukey") return reg::RobustKernel::Tukey;
  if (s == "cauchy") return reg::RobustKernel::Cauchy;
  return reg::RobustKernel::None;
}

Eigen::Isometry3d read_init(const std::string& path) {
  const json j = json_util::load_file(path);
  if (j.is_object())
    return json_util::rigid_transform(json_util::member(j, "target_from_source", path, ""), path,
                                      "target_from_source");
  return json_util::rigid_transform(j, path, "(top level)");
}

json matrix_json(const Eigen::MatrixXd& m) {
  json j = json::array();
  for (Eigen::Index r = 0; r < m.rows(); ++r) {
    json row = json::array();
    for (Eigen::Index c = 0; c < m.cols(); ++c) row.push_back(m(r, c));
    j.push_back(row);
  }
  return j;
}

// The target's near-revolution axis when geometry estimated one (null otherwise): poses turned
// about it were tried before the result was trusted.
json axis_json(const std::optional<reg::SymmetryAxis>& axis) {
  if (!axis) return nullptr;
  const Eigen::Vector3d& p = axis->point;
  const Eigen::Vector3d& d = axis->direction;
  return {{"point_mm", {p.x(), p.y(), p.z()}}, {"direction", {d.x(), d.y(), d.z()}}};
}

// What the photometric step after ICP did (register/photometric.hpp); it runs on the texture path
// only, and needs the target's camera (a capture directory has one, a PLY does not).
json photometric_json(const reg::PhotometricResult& r) {
  return {{"applied", r.applied},
          {"reason", r.reason},
          {"iterations", r.iterations},
          {"photometric_pairs", r.photometric_pairs},
          {"geometric_pairs", r.geometric_pairs},
          {"normalized_residual_sigma", r.photometric_sigma},
          {"change_deg", r.change_rad * 180.0 / std::numbers::pi},
          {"change_mm", r.change_mm}};
}

json result_json(const reg::PairwiseResult& r, const RegisterOptions& o) {
  const reg::RegistrationResult& f = r.result;
  return {{"source", o.source},
          {"target", o.target},
          {"target_from_source", json_util::to_json(f.target_from_source)},
          {"convention", "p_target = target_from_source * p_source (mm), 4x4 row-major"},
          {"status", reg::to_string(f.status)},
          {"trustworthy", f.trustworthy()},
          {"reason", f.reason},
          {"converged", f.converged},
          {"iterations", f.iterations},
          {"fitness", f.fitness},
          {"inlier_rmse_mm", f.inlier_rmse_mm},
          {"correspondences", f.correspondences},
          {"information", matrix_json(f.information)},
          {"information_order", "rx ry rz (rad) tx ty tz (mm), about the source centroid"},
          {"information_eigenvalues", matrix_json(f.information_eigenvalues.transpose())[0]},
          {"condition_ratio", f.condition_ratio},
          {"method", o.method},
          {"kernel", o.kernel},
          {"coarse",
           {{"method", r.coarse_method},
            {"status", reg::to_string(r.coarse.status)},
            {"reason", r.coarse.reason},
            {"target_from_source", json_util::to_json(r.coarse.target_from_source)},
            {"ms", r.coarse_ms}}},
          {"photometric", photometric_json(r.photometric)},
          {"fine_ms", r.fine_ms},
          {"target_revolution_axis", axis_json(r.estimated_target_axis)}};
}

int run_register(const RegisterOptions& o) {
  std::vector<std::filesystem::path> inputs{o.source, o.target};
  if (!o.init.empty()) inputs.push_back(o.init);
  check_output_path(o.out, OutputKind::File, inputs);
  reg::PairwiseParams p;
  p.coarse = reg::coarse_method_from_string(o.coarse, "--coarse");
  p.icp.method = method_from(o.method);
  p.icp.kernel = kernel_from(o.kernel);
  p.icp.max_iterations = o.max_iterations;
  p.icp.max_source_points = o.max_source_points;
  p.icp.max_distance_schedule_mm = o.schedule;
  p.photometric.enabled = o.photometric;
  std::optional<Eigen::Isometry3d> init;
  if (!o.init.empty()) init = read_init(o.init);
  reg::ViewLoadParams lp;
  lp.scale = o.scale;
  reg::View source = reg::load_view(o.source, lp);
  reg::View target = reg::load_view(o.target, lp);
  const reg::PairwiseResult r = reg::register_views(source, target, p, init);
  write_text_file(o.out, result_json(r, o).dump(2) + "\n");
  const auto& f = r.result;
  std::cout << "registered " << o.source << " onto " << o.target << ": " << reg::to_string(f.status)
            << (f.reason.empty() ? "" : " (" + f.reason + ")") << "\n  coarse " << r.coarse_method
            << " " << reg::to_string(r.coarse.status) << " in " << r.coarse_ms << " ms, fine "
            << f.iterations << " iterations in " << r.fine_ms << " ms, fitness " << f.fitness
            << ", inlier RMSE " << f.inlier_rmse_mm * 1000.0 << " um\nwrote " << o.out << "\n";
  return f.trustworthy() ? 0 : 1;
}

}  // namespace

void add_register_command(CLI::App& app, int& exit_code) {
  auto o = std::make_shared<RegisterOptions>();
  CLI::App* sub = app.add_subcommand(
      "register",
      "Align SOURCE onto TARGET (views: capture dirs, organized or plain PLY/PCD). Exit 0 when "
      "the result is trustworthy, 1 when not (status says why), 2 on bad input");
  sub->add_option("source", o->source, "Source view")->required();
  sub->add_option("target", o->target, "Target view")->required();
  sub->add_option("--init", o->init,
                  "Initial target_from_source: JSON {\"target_from_source\": 4x4} or a 4x4 "
                  "array (skips the coarse stage)");
  sub->add_option("--coarse", o->coarse,
                  "Coarse stage: auto (texture if both views have it, else geometry), texture, "
                  "geometry (FPFH), none")
      ->capture_default_str()
      ->check(CLI::IsMember({"auto", "texture", "geometry", "none"}));
  sub->add_option("--method", o->method, "Fine stage ICP")
      ->capture_default_str()
      ->check(CLI::IsMember({"point-to-point", "point-to-plane", "gicp"}));
  sub->add_option("--kernel", o->kernel, "Robust kernel of the fine stage")
      ->capture_default_str()
      ->check(CLI::IsMember({"none", "huber", "tukey", "cauchy"}));
  sub->add_option("--schedule", o->schedule,
                  "Correspondence distances (mm) of the ICP stages, decreasing")
      ->capture_default_str()
      ->expected(1, 16);
  sub->add_option("--max-iterations", o->max_iterations, "ICP iterations over all stages")
      ->capture_default_str()
      ->check(CLI::Range(1, 100000));
  sub->add_option("--max-source-points", o->max_source_points,
                  "ICP uses at most this many source points (0 = all), drawn deterministically")
      ->capture_default_str();
  sub->add_option("--scale", o->scale,
                  "Multiply PLY/PCD coordinates by this (1000 for clouds in metres)")
      ->capture_default_str()
      ->check(kPositive);
  sub->add_flag("!--no-photometric", o->photometric,
                "Keep the ICP pose: no photometric refinement on the two views' texture after it "
                "(it runs when the texture stage found the pose and the target has a camera)");
  sub->add_option("-o,--output", o->out, "Result JSON")->capture_default_str();
  sub->callback([o, &exit_code] { exit_code = run_register(*o); });
}

}  // namespace inspect3d::cli
