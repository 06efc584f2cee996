// inspect3d calibrate POSE_DIR... -o rig.json: camera + projector calibration from board poses
// (sl/calibration_capture.hpp) with a checkerboard or a ChArUco board (sl/calibration_charuco.hpp).
// Each flag left unset takes its value from --recipe. The rig written holds only what was
// estimated, with the 1-sigma of every estimated parameter and the per-view RMS
// (sl/calibration_report.hpp, docs/rig-formats.md "Calibration output").
#include <cmath>
#include <filesystem>
#include <iostream>
#include <limits>
#include <nlohmann/json.hpp>
#include <sstream>

#include "commands.hpp"
#include "inspect3d/core/atomic_file.hpp"
#include "inspect3d/core/error.hpp"
#include "inspect3d/core/format.hpp"
#include "inspect3d/sl/calibration_capture.hpp"
#include "inspect3d/sl/calibration_report.hpp"
#include "progress.hpp"

namespace inspect3d::cli {

namespace {

constexpr double kUnset = std::numeric_limits<double>::quiet_NaN();

struct CalibrateOptions {
  std::vector<std::string> poses;
  std::string output;
  std::string report;
  std::string recipe = "procam";
  std::string board = "checkerboard";
  int cols = 9, rows = 7;             // checkerboard inner corners
  int squares_x = 10, squares_y = 8;  // ChArUco squares
  double square_mm = 75.0;
  double marker_mm = 0.0;  // 0 = 0.75 * square_mm
  std::string dictionary = "DICT_5X5_100";
  std::string corner_image;     // "" = recipe
  int subpix_half_window = -1;  // -1 = recipe
  int window_half_px = -1;
  int min_pixels = -1;
  std::string homography;
  double min_modulation_dn = kUnset;
  double gray_min_diff_dn = kUnset;
  std::string camera_flags = "recipe";
  std::string projector_flags = "recipe";
  bool cameras_only = false;
  bool json = false;
  bool quiet = false;
};

sl::CaptureCalibrationParams recipe_params(const std::string& name) {
  if (name == "procam") return sl::procam_recipe();
  if (name == "slstudio") return sl::slstudio_recipe();
  throw InputError("calibrate: --recipe: unknown recipe '" + name + "' (procam, slstudio)");
}

// "none" or a comma list of flag names -> IntrinsicsFlags; "recipe" keeps `flags`.
void parse_flags(const std::string& text, const std::string& option, sl::IntrinsicsFlags& flags) {
  if (text == "recipe") return;
  flags = sl::IntrinsicsFlags{};
  if (text == "none" || text.empty()) return;
  std::stringstream ss(text);
  for (std::string item; std::getline(ss, item, ',');) {
    if (item == "use_intrinsic_guess")
      flags.use_intrinsic_guess = true;
    else if (item == "fix_aspect_ratio")
      flags.fix_aspect_ratio = true;
    else if (item == "fix_principal_point")
      flags.fix_principal_point = true;
    else if (item == "zero_tangent_dist")
      flags.zero_tangent_dist = true;
    else if (item == "fix_k1")
      flags.fix_k1 = true;
    else if (item == "fix_k2")
      flags.fix_k2 = true;
    else if (item == "fix_k3")
      flags.fix_k3 = true;
    else
      throw InputError("calibrate: " + option + ": unknown flag '" + item +
                       "' (use_intrinsic_guess, fix_aspect_ratio, fix_principal_point, "
                       "zero_tangent_dist, fix_k1, fix_k2, fix_k3, or none)");
  }
}

sl::HomographyMethod homography_method(const std::string& s) {
  if (s == "ls") return sl::HomographyMethod::LeastSquares;
  if (s == "lmeds") return sl::HomographyMethod::Lmeds;
  if (s == "ransac") return sl::HomographyMethod::Ransac;
  throw InputError("calibrate: --homography: unknown method '" + s + "' (ls, lmeds, ransac)");
}

sl::BoardSpec board_spec(const CalibrateOptions& o) {
  if (o.board == "checkerboard") {
    if (o.cols < 2 || o.rows < 2 || !(o.square_mm > 0))
      throw InputError("calibrate: --cols/--rows need >= 2 inner corners and --square-mm > 0");
    return {o.cols, o.rows, o.square_mm};
  }
  if (o.board != "charuco")
    throw InputError("calibrate: --board: '" + o.board +
                     "' is not supported (checkerboard, charuco)");
  if (o.squares_x < 3 || o.squares_y < 3)
    throw InputError("calibrate: --squares-x/--squares-y: " + std::to_string(o.squares_x) + " x " +
                     std::to_string(o.squares_y) + ", need >= 3 x 3 squares");
  sl::BoardSpec b{o.squares_x - 1, o.squares_y - 1, o.square_mm};
  b.type = sl::BoardType::Charuco;
  b.marker_mm = o.marker_mm;
  b.dictionary = o.dictionary;
  sl::validate_board(b, "calibrate (--square-mm, --marker-mm, --dictionary)");
  return b;
}

sl::CaptureCalibrationParams build_params(const CalibrateOptions& o) {
  sl::CaptureCalibrationParams p = recipe_params(o.recipe);
  p.solve.board = board_spec(o);
  p.solve.calibrate_projector = !o.cameras_only;
  if (o.corner_image == "white")
    p.corner_image = sl::CornerImageSource::White;
  else if (o.corner_image == "modulation")
    p.corner_image = sl::CornerImageSource::Modulation;
  else if (!o.corner_image.empty())
    throw InputError("calibrate: --corner-image: '" + o.corner_image + "' (white, modulation)");
  if (o.subpix_half_window >= 0) p.corners.subpix_half_window_px = o.subpix_half_window;
  if (o.window_half_px >= 0) p.projector.half_window_px = o.window_half_px;
  if (o.min_pixels >= 0) p.projector.min_pixels = o.min_pixels;
  if (!o.homography.empty()) p.projector.method = homography_method(o.homography);
  if (!std::isnan(o.min_modulation_dn)) p.decode.min_modulation_dn = o.min_modulation_dn;
  if (!std::isnan(o.gray_min_diff_dn)) p.decode.gray_min_diff_dn = o.gray_min_diff_dn;
  parse_flags(o.camera_flags, "--camera-flags", p.solve.camera_flags);
  parse_flags(o.projector_flags, "--projector-flags", p.solve.projector_flags);
  return p;
}

void print_summary(const nlohmann::json& s, std::ostream& out) {
  auto device = [&](const nlohmann::json& d) {
    out << "  " << d["name"].get<std::string>() << ": rms " << d["rms_px"].get<double>()
        << " px over " << d["views"].get<int>() << " views, f = (" << d["fx_px"].get<double>()
        << ", " << d["fy_px"].get<double>() << ") px, c = (" << d["cx_px"].get<double>() << ", "
        << d["cy_px"].get<double>() << ") px\n";
  };
  for (const auto& c : s["cameras"]) device(c);
  if (s.contains("projector")) device(s["projector"]);
  if (s.contains("projector_from_camera")) {
    const auto& t = s["projector_from_camera"];
    out << "  stereo rms " << t["rms_px"].get<double>() << " px, t = " << t["t_mm"].dump()
        << " mm, rotation " << t["rotation_deg"].get<double>() << " deg\n";
  }
  for (const auto& p : s["skipped_poses"]) out << "  skipped " << p.get<std::string>() << "\n";
}

// "  cam0 1-sigma: fx 0.41, fy 0.41, cx 0.32, cy 0.3 px, k1 0.0012"
void print_sigmas(const std::string& name, const sl::IntrinsicsUncertainty& u, std::ostream& out) {
  out << "  " << name << " 1-sigma:";
  const char* sep = " ";
  for (const sl::ParameterSigma& p : u.parameters) {
    const bool px = p.name[0] == 'f' || p.name[0] == 'c';
    out << sep << p.name << " " << format_number(p.sigma, 2) << (px ? " px" : "");
    sep = ", ";
  }
  out << "\n";
}

void print_pose_sigma(const std::string& name, const sl::ExtrinsicsUncertainty& u,
                      std::ostream& out) {
  constexpr double kDeg = 180.0 / 3.14159265358979323846;
  const Eigen::Vector3d r = u.rotation_rad * kDeg, t = u.translation_mm;
  out << "  " << name << " pose 1-sigma: rotation (" << format_number(r.x(), 2) << ", "
      << format_number(r.y(), 2) << ", " << format_number(r.z(), 2) << ") deg, t ("
      << format_number(t.x(), 2) << ", " << format_number(t.y(), 2) << ", "
      << format_number(t.z(), 2) << ") mm\n";
}

void print_uncertainty(const sl::CalibrationRun& run, std::ostream& out) {
  const sl::CalibrationResult& r = run.result;
  const sl::RigUncertainty& u = run.uncertainty;
  if (!run.uncertainty_status.empty())
    out << "  no 1-sigma in the rig file: " << run.uncertainty_status << "\n";
  for (size_t c = 0; c < u.cameras.size(); ++c)
    print_sigmas(r.rig.cameras[c].name, u.cameras[c], out);
  for (size_t c = 0; c < u.camera_stereo.size(); ++c)
    print_pose_sigma(r.rig.cameras[c + 1].name, u.camera_stereo[c], out);
  if (u.projector) print_sigmas(r.rig.projector.name, *u.projector, out);
  if (u.projector_stereo) print_pose_sigma(r.rig.projector.name, *u.projector_stereo, out);
}

// The output policy for the rig and the report, before the (slow) calibration: neither may be a
// pose directory or above one, and they must be two different files.
void check_outputs(const CalibrateOptions& o, const std::vector<std::filesystem::path>& poses) {
  const auto rig = check_output_path(o.output, OutputKind::File, poses);
  if (o.report.empty()) return;
  if (check_output_path(o.report, OutputKind::File, poses) == rig)
    throw input_error(o.report, "--report", "is the same file as -o; name another file");
}

// Rig and report are written all or none (write_files_atomically).
void write_outputs(const CalibrateOptions& o, const sl::CalibrationRun& run,
                   const nlohmann::json& summary) {
  auto text_writer = [](std::string text) {
    return
        [text = std::move(text)](const std::filesystem::path& tmp) { write_text_file(tmp, text); };
  };
  std::vector<OutputFile> files{
      {o.output, text_writer(sl::calibrated_rig_json(run).dump(2) + "\n")}};
  if (!o.report.empty()) files.push_back({o.report, text_writer(summary.dump(2) + "\n")});
  write_files_atomically(files);
}

int run_calibrate(const CalibrateOptions& o) {
  const sl::CaptureCalibrationParams params = build_params(o);
  std::vector<std::filesystem::path> dirs(o.poses.begin(), o.poses.end());
  check_outputs(o, dirs);
  const sl::CalibrationRun run = [&] {
    Progress progress("calibrate", o.quiet);  // cleared before the summary is printed
    return sl::calibrate_captures_with_uncertainty(dirs, params, progress.callback("pose"));
  }();
  const sl::CalibrationResult& r = run.result;
  const nlohmann::json summary = sl::calibration_summary_json(r);
  write_outputs(o, run, summary);
  if (o.json) {
    std::cout << summary.dump() << "\n";
  } else {
    std::cout << "calibrated " << r.used_poses.size() << " poses -> " << o.output << "\n";
    print_summary(summary, std::cout);
    print_uncertainty(run, std::cout);
  }
  return 0;
}

}  // namespace

void add_calibrate_command(CLI::App& app, int& exit_code) {
  auto o = std::make_shared<CalibrateOptions>();
  CLI::App* sub = app.add_subcommand(
      "calibrate",
      "Calibrate camera(s) and projector from board poses: one capture directory per pose "
      "(or a directory of per-axis captures). Writes a rig JSON with camera 0 as the world "
      "frame, holding only the estimated values, each with its 1-sigma, and the per-view RMS "
      "(docs/rig-formats.md). Flags left unset take the --recipe value.");
  sub->add_option("poses", o->poses, "Pose capture directories (>= 3)")->required();
  sub->add_option("-o,--output", o->output, "Output rig JSON")->required();
  sub->add_option("--report", o->report,
                  "Also write the calibration summary JSON here (rig and report: both or none)");
  sub->add_flag("--json", o->json, "Print the summary as one JSON object");
  sub->add_flag("--quiet,-q", o->quiet, "No progress display (it is shown only on a terminal)");
  sub->add_option("--recipe", o->recipe,
                  "procam: white image, no cornerSubPix, 17x17 least-squares homographies, "
                  ">= 64 px, all intrinsics free; slstudio: modulation image, cornerSubPix 5, "
                  "+-10 px LMEDS, >= 50 px, fixed aspect/k2/k3/tangential (camera also c)")
      ->capture_default_str();
  sub->add_option("--board", o->board,
                  "checkerboard (every inner corner must be seen) | charuco (ArUco markers in "
                  "the white squares identify the corners: partial views count)")
      ->capture_default_str();
  sub->add_option("--cols", o->cols, "Checkerboard: inner corners per row")->capture_default_str();
  sub->add_option("--rows", o->rows, "Checkerboard: inner corners per column")
      ->capture_default_str();
  sub->add_option("--squares-x", o->squares_x,
                  "ChArUco: squares per row (OpenCV squaresX; inner corners = squares - 1)")
      ->capture_default_str();
  sub->add_option("--squares-y", o->squares_y, "ChArUco: squares per column (OpenCV squaresY)")
      ->capture_default_str();
  sub->add_option("--square-mm", o->square_mm, "Square side, mm")->capture_default_str();
  sub->add_option("--marker-mm", o->marker_mm,
                  "ChArUco: marker side, mm, < --square-mm (default 0 = 0.75 * square)")
      ->capture_default_str();
  sub->add_option("--dictionary", o->dictionary,
                  "ChArUco: OpenCV predefined dictionary (DICT_4X4_50 .. DICT_7X7_1000, "
                  "DICT_ARUCO_ORIGINAL, DICT_APRILTAG_16h5/25h9/36h10/36h11), with at least "
                  "squares_x * squares_y / 2 markers")
      ->capture_default_str();
  sub->add_option("--corner-image", o->corner_image,
                  "white | modulation (default: recipe; procam white, slstudio modulation)");
  sub->add_option("--subpix-half-window-px", o->subpix_half_window,
                  "cornerSubPix half window, 0 = off (default: recipe; procam 0, slstudio 5)");
  sub->add_option("--window-half-px", o->window_half_px,
                  "Local homography half window (default: recipe; procam 8, slstudio 10)");
  sub->add_option("--min-pixels", o->min_pixels,
                  "Fewest decoded pixels per homography (default: recipe; procam 64, slstudio 50)");
  sub->add_option("--homography", o->homography,
                  "ls | lmeds | ransac (default: recipe; procam ls, slstudio lmeds)");
  sub->add_option("--min-modulation-dn", o->min_modulation_dn,
                  "Decode: min modulation / white-black contrast, DN (default: recipe; procam "
                  "40.5, slstudio 3.33)");
  sub->add_option("--gray-min-diff-dn", o->gray_min_diff_dn,
                  "Decode: min |I - I_inv| of every Gray bit, DN (default: recipe; 5)");
  sub->add_option("--camera-flags", o->camera_flags,
                  "Comma list of use_intrinsic_guess, fix_aspect_ratio, fix_principal_point, "
                  "zero_tangent_dist, fix_k1, fix_k2, fix_k3; 'none'; or 'recipe'")
      ->capture_default_str();
  sub->add_option("--projector-flags", o->projector_flags, "Same for the projector")
      ->capture_default_str();
  sub->add_flag(
      "--cameras-only", o->cameras_only,
      "Calibrate the cameras only (the rig file then marks the projector not calibrated, with "
      "its size)");
  sub->callback([o, &exit_code] { exit_code = run_calibrate(*o); });
}

}  // namespace inspect3d::cli
