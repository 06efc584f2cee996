// inspect3d capture import IMAGES_DIR --sequence SEQ --rig RIG -o CAPTURE: a capture manifest for
// frames that another system wrote (its names, its order), without copying them. The files of
// each camera are taken in natural order and mapped to the sequence's frame formulas by order
// rules (core/capture_import.hpp); the rig file (any format sl/rig_file.hpp reads) is fitted to
// the files (camera names, frame sizes, projector size: sl::rig_for_capture). Everything is
// checked before the manifest is written, atomically. docs/capture-format.md §4.3.
#include <filesystem>
#include <iomanip>
#include <iostream>
#include <memory>
#include <nlohmann/json.hpp>
#include <set>

#include "commands.hpp"
#include "inspect3d/core/atomic_file.hpp"
#include "inspect3d/core/capture_import.hpp"
#include "inspect3d/core/error.hpp"
#include "inspect3d/core/json_util.hpp"
#include "inspect3d/sl/rig_file.hpp"
#include "sequence_arg.hpp"

namespace inspect3d::cli {

namespace fs = std::filesystem;
using nlohmann::json;

namespace {

struct ImportOptions {
  std::string images;
  std::string sequence;
  std::string rig;
  std::string rig_names;             // comma list, "" = the file's
  std::vector<std::string> cameras;  // NAME=FOLDER|GLOB
  std::string order;                 // JSON file or comma list of rules
  int bit_depth = 0;                 // 0 = the files' container depth
  std::string out;
  bool json = false;
};

bool order_is_file(const std::string& order) {
  return fs::is_regular_file(order) ||
         (order.size() > 5 && order.substr(order.size() - 5) == ".json");
}

Rig read_rig(const ImportOptions& o) {
  sl::OpenCvReadParams params;
  params.names = split_list(o.rig_names, "--rig-names");
  Rig rig = sl::load_rig_file(o.rig, params);
  if (sl::rig_file_format(o.rig) == sl::RigFileFormat::Json && !params.names.empty()) {
    // The OpenCV reader renames itself; a JSON rig is renamed here, as `rig convert` does.
    if (params.names.size() != rig.cameras.size() + (rig.projector.calibrated ? 1 : 0))
      throw input_error(o.rig, "--rig-names", "one name per camera (then the projector) needed");
    for (size_t i = 0; i < rig.cameras.size(); ++i) rig.cameras[i].name = params.names[i];
    if (rig.projector.calibrated) rig.projector.name = params.names.back();
  }
  return rig;
}

SequenceSpec read_sequence(const ImportOptions& o, const Rig& rig) {
  const PinholeModel& pm = rig.projector.device.model;
  SequenceSpec s;
  try {
    s = sequence_from_arg(o.sequence, pm.width, pm.height);
  } catch (const InputError& e) {
    // A file names itself; a family name is named here. An unknown projector size is the rig's
    // (an uncalibrated projector states none), so say where it can be given.
    std::string what = e.what();
    if (what.rfind(o.sequence, 0) != 0) what = "--sequence " + o.sequence + ": " + what;
    if ((pm.width <= 0 || pm.height <= 0) && what.find("projector_width") != std::string::npos)
      what += " (the rig " + o.rig +
              " does not give the projector's size: state projector_width and projector_height "
              "in the sequence file)";
    throw InputError(what);
  }
  if (s.projector_width <= 0 || s.projector_height <= 0)
    throw input_error(o.sequence, "sequence.projector_width/projector_height",
                      "not stated, and the rig " + o.rig +
                          " does not give the projector's size (uncalibrated projector)");
  return s;
}

std::vector<CameraSource> camera_sources(const ImportOptions& o, const Rig& rig) {
  std::vector<std::string> names;
  for (const RigCamera& c : rig.cameras) names.push_back(c.name);
  if (o.cameras.empty()) return default_camera_sources(o.images, names);
  std::vector<CameraSource> out;
  std::set<std::string> seen;
  for (const std::string& arg : o.cameras) {
    const size_t eq = arg.find('=');
    if (eq == std::string::npos || eq == 0 || eq + 1 == arg.size())
      throw input_error("--camera " + arg, "", "expected NAME=FOLDER or NAME=GLOB");
    CameraSource s{arg.substr(0, eq), arg.substr(eq + 1)};
    if (!rig.camera(s.camera))
      throw input_error("--camera " + arg, "",
                        "\"" + s.camera + "\" is no camera of the rig " + o.rig);
    if (!seen.insert(s.camera).second)
      throw input_error("--camera " + arg, "", "camera \"" + s.camera + "\" given twice");
    out.push_back(s);
  }
  for (const std::string& n : names)
    if (!seen.count(n))
      throw input_error(o.rig, "cameras",
                        "camera \"" + n + "\" has no --camera: give every rig camera its files");
  return out;
}

json order_rules(const ImportOptions& o) {
  if (o.order.empty()) return json::array();
  if (order_is_file(o.order)) return json_util::load_file(o.order);
  json rules = json::array();
  for (const std::string& item : split_list(o.order, "--order")) {
    // Roles always hold letters, so an item of digits only is a frame index.
    const bool index = item.size() < 9 && item.find_first_not_of("0123456789") == std::string::npos;
    if (index)
      rules.push_back(std::stoi(item));
    else
      rules.push_back(item);
  }
  return rules;
}

std::string source_text(const fs::path& images, const CameraSource& s) {
  return (images / (s.pattern.empty() ? s.camera : s.pattern)).lexically_normal().string();
}

// The table on stdout: frame k, its formula, and each camera's file (relative to IMAGES_DIR).
void print_table(const CaptureManifest& m, const fs::path& images) {
  std::cout << "frame  formula" << std::string(36, ' ');
  for (const CameraFrames& c : m.cameras) std::cout << "  " << c.camera;
  std::cout << "\n";
  for (size_t k = 0; k < m.frames.size(); ++k) {
    std::cout << std::setw(5) << k << "  " << std::left << std::setw(43)
              << describe_formula(m.frames[k]) << std::right;
    for (const CameraFrames& c : m.cameras)
      std::cout << "  " << fs::path(c.files[k]).lexically_relative(images).string();
    std::cout << "\n";
  }
}

json summary(const CaptureManifest& m, const fs::path& images, const std::string& out) {
  json j = {{"status", "ok"},
            {"output", out},
            {"manifest", (fs::path(out) / "manifest.json").string()},
            {"sequence", sequence_to_json(m.sequence)},
            {"cameras", json::array()},
            {"frames", json::array()}};
  for (size_t i = 0; i < m.cameras.size(); ++i) {
    const PinholeModel& pm = m.rig.cameras[i].device.model;
    j["cameras"].push_back({{"name", m.cameras[i].camera},
                            {"width", pm.width},
                            {"height", pm.height},
                            {"bit_depth", m.cameras[i].bit_depth}});
  }
  for (size_t k = 0; k < m.frames.size(); ++k) {
    json files = json::object();
    for (const CameraFrames& c : m.cameras)
      files[c.camera] = fs::path(c.files[k]).lexically_relative(images).string();
    j["frames"].push_back(
        {{"index", k}, {"formula", frame_to_json(m.frames[k])}, {"files", files}});
  }
  return j;
}

int run_import(const ImportOptions& o) {
  std::vector<fs::path> inputs{o.images, o.rig, o.sequence};
  if (!o.order.empty() && order_is_file(o.order)) inputs.emplace_back(o.order);
  const fs::path target = check_output_path(o.out, OutputKind::Directory, inputs);
  if (!fs::is_directory(o.images)) throw input_error(o.images, "", "images folder does not exist");
  const fs::path images = fs::weakly_canonical(fs::absolute(o.images));
  const Rig rig = read_rig(o);
  const SequenceSpec sequence = read_sequence(o, rig);
  std::vector<ImportedCamera> cams;
  for (const CameraSource& s : camera_sources(o, rig))
    cams.push_back({s.camera, source_text(o.images, s), list_camera_files(images, s)});
  const std::string order_where = order_is_file(o.order) ? o.order : "--order " + o.order;
  const std::vector<int> order = frame_order(make_frames(sequence), order_rules(o), order_where);
  CaptureManifest m = imported_manifest(rig, sequence, order, cams);
  m.rig = sl::rig_for_capture(rig, o.rig, m, images);  // names, frame sizes, projector size
  check_frame_files(m, o.bit_depth);
  m.extra = {{"imported_by", "inspect3d capture import"},
             {"images", images.string()},
             {"rig_file", fs::absolute(o.rig).lexically_normal().string()},
             {"order", order_rules(o)}};
  const CaptureManifest stored = with_paths_relative_to(m, target);
  const json manifest = manifest_to_json(stored);
  (void)manifest_from_json(manifest, (target / "manifest.json").string());  // loads as written
  write_directory_atomically(o.out, [&](const fs::path& dir) {
    write_text_file(dir / "manifest.json", manifest.dump(1) + "\n");
  });
  if (o.json) {
    std::cout << summary(m, images, o.out) << "\n";
    return 0;
  }
  print_table(m, images);
  std::cout << "wrote " << (fs::path(o.out) / "manifest.json").string() << ": " << m.frames.size()
            << " frames x " << m.cameras.size() << " camera(s), sequence '" << sequence.family
            << "' " << sequence.projector_width << "x" << sequence.projector_height
            << " (frames not copied: paths relative to " << o.out << ")\n";
  return 0;
}

}  // namespace

void add_capture_command(CLI::App& app, int& exit_code) {
  CLI::App* cap = app.add_subcommand("capture", "Captures from other systems");
  cap->require_subcommand(1);
  auto o = std::make_shared<ImportOptions>();
  CLI::App* sub = cap->add_subcommand(
      "import",
      "Write a capture manifest for image files another system wrote (docs/capture-format.md "
      "§4.3): each camera's files in natural order (im2 before im10), mapped to the sequence's "
      "frames by --order, checked (counts, sizes against the rig, decoding); prints which file "
      "holds which frame formula. Exit 0: written; 2: bad input (nothing written)");
  sub->add_option("images", o->images,
                  "Images folder: one subfolder per rig camera (named like the camera), or the "
                  "images themselves for a one-camera rig, or see --camera")
      ->required();
  sub->add_option("--sequence,-s", o->sequence, kSequenceHelp)->required();
  sub->add_option("--rig", o->rig,
                  "Rig file: .json (inspect3d), .yml/.yaml/.xml (OpenCV FileStorage, SLStudio's "
                  "calibration.xml; docs/rig-formats.md)")
      ->required();
  sub->add_option("--rig-names", o->rig_names,
                  "Comma list of names for the rig file's devices in file order (cameras, then a "
                  "calibrated projector), as `rig convert --names`; e.g. cam2,cam1 for the "
                  "statue set, whose file names are swapped relative to its calibration");
  sub->add_option("--camera", o->cameras,
                  "NAME=FOLDER or NAME='[FOLDER/]GLOB' (repeat for each camera, in the order the "
                  "manifest lists them): the camera's files, relative to the images folder")
      ->expected(1)
      ->take_all();
  sub->add_option("--order", o->order,
                  "Which frame each file holds, in the files' natural order: a comma list of "
                  "role globs (or frame indices) taking the sequence's frames in turn (e.g. "
                  "'gray*,white,black' for "
                  "OpenCV GrayCodePattern captures, whose white and black come last), or a JSON "
                  "file (\"order\": globs, frame indices or formulas; or \"frames\" as in "
                  "patterns' sequence.json). Default: projection order");
  sub->add_option("--bit-depth", o->bit_depth,
                  "Significant bits of the frames (10, 12 or 16 for 16-bit files; default: the "
                  "files' depth)")
      ->check(CLI::IsMember({8, 10, 12, 16}));
  sub->add_option("-o,--output", o->out,
                  "Capture folder to write (manifest.json): new, empty, or one inspect3d wrote")
      ->required();
  sub->add_flag("--json", o->json,
                "Print one JSON object (status, output, sequence, cameras, frames with formula "
                "and files) instead of the table");
  sub->callback([o, &exit_code] { exit_code = run_import(*o); });
}

}  // namespace inspect3d::cli
