// inspect3d demo: the whole chain on the demo part, with the virtual scanner standing in for the
// hardware: the golden end cover (its CAD) becomes a standard library of keyframes; the same
// part with two defects is turned by hand in front of the structured-light scanner; every view
// is reconstructed, aligned to the library on its own, measured and judged; a report is written.
#include <chrono>
#include <cmath>
#include <filesystem>
#include <iostream>
#include <nlohmann/json.hpp>

#include "commands.hpp"
#include "inspect3d/core/atomic_file.hpp"
#include "inspect3d/core/rig.hpp"
#include "inspect3d/inspect/reference.hpp"
#include "inspect3d/register/library.hpp"
#include "inspect3d/sim/scenes.hpp"
#include "inspect_run.hpp"
#include "simulate_run.hpp"

namespace inspect3d::cli {

namespace {

namespace fs = std::filesystem;

constexpr int kDemoViews = 8;
constexpr int kDemoKeyframes = 12;
constexpr double kDemoTolerance = 0.05;  // mm: the pasted patch and the dent are 0.1 mm

double seconds_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

// Step 1: the golden part's library, from its CAD mesh rendered with the same printed speckle
// the physical part carries (texture features need it; docs/library-format.md).
reg::StandardLibrary demo_library(const fs::path& dir, const std::string& shown) {
  const auto t0 = std::chrono::steady_clock::now();
  reg::MeshLibraryParams p;
  p.keyframes = kDemoKeyframes;
  p.texture.kind = sim::SolidTexture::Kind::Speckle;
  reg::StandardLibrary lib = reg::build_library_from_mesh(
      sim::make_end_cover_scene({}).merged_mesh(), sim::binned_rig(default_rig(), 2), p);
  lib.info["source"] = "inspect3d demo: clean end cover CAD (sim::make_end_cover_scene)";
  reg::write_library(dir, lib);
  std::cout << "1. library of the golden end cover: " << lib.keyframes.size()
            << " keyframes rendered from its CAD, model " << lib.model.size() << " points, "
            << std::lround(seconds_since(t0)) << " s -> " << shown << "\n";
  return lib;
}

// Step 2: the defective part turned by hand, one structured-light capture per view.
void demo_scans(const fs::path& dir, const std::string& shown, bool quiet) {
  SimulateOptions o;
  o.quiet = quiet;
  o.scene = "end_cover_defect";  // 0.1 mm pasted paper patch + 0.1 mm dent (scenes.hpp)
  o.motion = "hand-turned";
  o.views = kDemoViews;
  o.texture = "speckle";
  o.binning = 2;  // 640 x 480
  o.out = dir.string();
  std::cout << "2. scanning the same part with two defects, turned by hand (" << kDemoViews
            << " views, gray code + phase shift, 640x480) -> " << shown << "\n";
  struct Mute {  // the simulator's own summary is noise here; restored even if it throws
    std::streambuf* saved = std::cout.rdbuf(nullptr);
    ~Mute() { std::cout.rdbuf(saved); }
  } mute;
  run_motion_simulation(o);
}

int run_demo(bool quiet) {
  const std::string demo_dir = "inspect3d-demo";
  check_output_path(demo_dir, OutputKind::Directory);
  std::cout << "inspect3d demo: does this end cover match its CAD? (virtual scanner, default "
               "rig)\n";
  int rc = 2;
  write_directory_atomically(demo_dir, [&](const fs::path& tmp) {
    inspect::InspectionReference ref =
        inspect::reference_from_library(demo_library(tmp / "library", demo_dir + "/library"));
    ref.source = demo_dir + "/library";
    demo_scans(tmp / "scans", demo_dir + "/scans", quiet);
    std::cout << "3. inspecting each view against the library (tolerance +-" << kDemoTolerance
              << " mm): reconstruct, align, deviation, defects\n";
    inspect::InspectParams ip;
    ip.tolerance = inspect::ToleranceBand::symmetric(kDemoTolerance);
    auto load = [&](int k) {
      char name[32];
      std::snprintf(name, sizeof name, "view_%03d", k);
      reg::View v = reg::load_view(tmp / "scans" / name);
      v.name = demo_dir + "/scans/" + name;  // the name the user will find it under
      return v;
    };
    const int verdict_rc =
        inspect_and_report(load, kDemoViews, ref, ip, tmp / "report", quiet, demo_dir + "/report");
    rc = verdict_rc == 2 ? 2 : 0;  // the demo part is meant to fail: that is a successful demo
  });
  std::cout << "next: open " << demo_dir << "/report/report.html; the same steps by hand:\n"
            << "  inspect3d library build --mesh CAD.ply --texture speckle -o library\n"
            << "  inspect3d simulate --scene end_cover_defect --motion hand-turned --views "
            << kDemoViews << " --texture speckle --binning 2 -o scans\n"
            << "  inspect3d inspect -r library -s scans --tolerance " << kDemoTolerance
            << " -o report\n";
  return rc;
}

}  // namespace

void add_demo_command(CLI::App& app, int& exit_code) {
  CLI::App* sub = app.add_subcommand(
      "demo",
      "The whole chain with the virtual scanner: a standard library from the end cover's CAD, "
      "the same part with two defects scanned by hand-turning (8 structured-light views), each "
      "view aligned and inspected, a report with the verdict in ./inspect3d-demo/report "
      "(./inspect3d-demo is replaced only if inspect3d wrote it). Exit 0 when the chain ran");
  auto quiet = std::make_shared<bool>(false);
  sub->add_flag("--quiet,-q", *quiet, "No progress display and no per-view lines on stderr");
  sub->callback([quiet, &exit_code] { exit_code = run_demo(*quiet); });
}

}  // namespace inspect3d::cli
