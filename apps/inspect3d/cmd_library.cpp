// inspect3d library build | info: the standard library of a golden part (Qian2021 Sec. 2.2-2.3;
// docs/library-format.md): keyframe images, poses, cached ORB/SIFT features, the model once.
#include <chrono>
#include <iostream>
#include <nlohmann/json.hpp>

#include "commands.hpp"
#include "flag_checks.hpp"
#include "inspect3d/core/atomic_file.hpp"
#include "inspect3d/core/error.hpp"
#include "inspect3d/core/mesh_io.hpp"
#include "inspect3d/register/library.hpp"
#include "inspect3d/register/model.hpp"
#include "progress.hpp"

namespace inspect3d::cli {
namespace {

namespace fs = std::filesystem;

struct LibraryBuildOptions {
  std::vector<std::string> views;
  std::string mesh, out, texture = "none", rig = "default";
  int keyframes = reg::MeshLibraryParams{}.keyframes;
  int binning = 2;
  double mesh_scale = 1.0;
  double voxel_mm = reg::MeshLibraryParams{}.model_voxel_mm;
  double view_scale = 1.0;
  bool quiet = false;
};

reg::StandardLibrary library_from_views(const LibraryBuildOptions& o) {
  if (o.views.size() < 2) throw InputError("--views: a model needs at least 2 views");
  reg::ViewLoadParams lp;
  lp.scale = o.view_scale;
  std::vector<reg::View> views;
  Progress progress("library build", o.quiet);
  for (size_t i = 0; i < o.views.size(); ++i) {
    views.push_back(reg::load_view(o.views[i], lp));
    progress.update(static_cast<long>(i + 1), static_cast<long>(o.views.size()), "loading views");
  }
  const reg::ModelResult model =
      reg::build_model(views, {}, [&progress](int done, int total, const std::string& what) {
        progress.update(done, total, what);
      });
  progress.clear();
  if (model.keyframes.empty() || model.status == reg::RegistrationStatus::Failed)
    throw InputError("--views: the model could not be built (" +
                     std::string(reg::to_string(model.status)) + ": " + model.reason + ")");
  reg::StandardLibrary lib = reg::build_library_from_keyframes(
      views, model.keyframes, model.model_from_keyframe, model.model);
  lib.info["model_status"] = reg::to_string(model.status);
  lib.info["model_reason"] = model.reason;
  return lib;
}

reg::StandardLibrary library_from_mesh(const LibraryBuildOptions& o) {
  TriangleMesh mesh = read_mesh(o.mesh);
  if (mesh.empty()) throw input_error(o.mesh, "faces", "the mesh has no triangles");
  if (o.mesh_scale != 1.0)
    for (auto& v : mesh.vertices) v *= static_cast<float>(o.mesh_scale);
  reg::MeshLibraryParams p;
  p.keyframes = o.keyframes;
  p.model_voxel_mm = o.voxel_mm;
  if (o.texture == "speckle") p.texture.kind = sim::SolidTexture::Kind::Speckle;
  const Rig rig = sim::binned_rig(o.rig == "default" ? default_rig() : load_rig(o.rig), o.binning);
  reg::StandardLibrary lib = reg::build_library_from_mesh(mesh, rig, p);
  lib.info["mesh"] = o.mesh;
  lib.info["mesh_scale"] = o.mesh_scale;
  lib.info["binning"] = o.binning;
  return lib;
}

int run_build(const LibraryBuildOptions& o) {
  if (o.views.empty() == o.mesh.empty())
    throw InputError("library build: give either --views VIEW... or --mesh MESH");
  std::vector<fs::path> inputs(o.views.begin(), o.views.end());
  if (!o.mesh.empty()) inputs.push_back(o.mesh);
  check_output_path(o.out, OutputKind::Directory, inputs);
  const auto start = std::chrono::steady_clock::now();
  const reg::StandardLibrary lib = o.mesh.empty() ? library_from_views(o) : library_from_mesh(o);
  reg::write_library(o.out, lib);
  const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  std::cout << "built a library of " << lib.keyframes.size() << " keyframes, model "
            << lib.model.size() << " points, in " << s << " s\nwrote " << o.out << "\n";
  // A library of an untrustworthy model has wrong keyframe poses: written, but exit 1.
  const std::string status = lib.info.value("model_status", "ok");
  if (status == "ok") return 0;
  std::cerr << "inspect3d: warning: the model is not trustworthy (" << status
            << "), so some keyframe poses may be wrong: "
            << lib.info.value("model_reason", std::string()) << "\n";
  return 1;
}

int run_info(const std::string& dir) {
  const reg::StandardLibrary lib = reg::read_library(dir);
  std::cout << "library " << dir << " (" << lib.info.value("source", "?")
            << ")\n  model: " << lib.model.size() << " points (stored once)";
  if (lib.reference_mesh)
    std::cout << ", reference mesh " << lib.reference_mesh->triangles.size() << " triangles";
  std::cout << "\n  keyframes: " << lib.keyframes.size() << "\n";
  for (const auto& kf : lib.keyframes) {
    const Eigen::Vector3d facing =
        kf.keyframe_from_model.linear().transpose() * Eigen::Vector3d::UnitZ();
    std::cout << "    id " << kf.id << "  " << kf.image_file << " " << kf.image.width << "x"
              << kf.image.height << "  ORB " << kf.orb.size() << "  SIFT " << kf.sift.size()
              << "  camera " << (kf.camera ? "yes" : "no") << "  model direction facing the camera "
              << facing.transpose().format(Eigen::IOFormat(3, 0, " ", " ", "", "", "(", ")"))
              << "\n";
  }
  std::cout << "  memory: " << lib.memory_bytes() << " bytes in memory, "
            << reg::library_disk_bytes(dir) << " bytes on disk\n";
  return 0;
}

}  // namespace

void add_library_command(CLI::App& app, int& exit_code) {
  CLI::App* lib = app.add_subcommand(
      "library", "Standard library of a golden part: keyframe images, poses, features, one model");
  lib->require_subcommand(1);
  auto o = std::make_shared<LibraryBuildOptions>();
  CLI::App* build = lib->add_subcommand(
      "build",
      "Build from a scan (--views: build_model's keyframes) or a CAD mesh (--mesh). Exit 0 "
      "ok, 1 when the scan's model is not trustworthy (library written, status in its info), 2 "
      "on bad input");
  build->add_option("--views", o->views, "Views in capture order (capture dirs, organized PLY)");
  build->add_option("--mesh", o->mesh, "CAD mesh (.stl, .obj, .ply), mm")->check(CLI::ExistingFile);
  build
      ->add_option("--keyframes", o->keyframes,
                   "Planned keyframes of --mesh (spiral over all sides)")
      ->capture_default_str()
      ->check(CLI::Range(1, 1000));
  build->add_option("--texture", o->texture, "Virtual part texture of --mesh")
      ->capture_default_str()
      ->check(CLI::IsMember({"none", "speckle"}));
  build->add_option("--mesh-scale", o->mesh_scale, "Multiply mesh coordinates (1000 for metres)")
      ->capture_default_str()
      ->check(kPositive);
  build->add_option("--voxel", o->voxel_mm, "Model voxel of --mesh, mm")
      ->capture_default_str()
      ->check(kPositive);
  build->add_option("--rig", o->rig, "Rig JSON of the virtual scanner, or 'default'")
      ->capture_default_str();
  build->add_option("--binning", o->binning, "Camera binning of the virtual scanner")
      ->capture_default_str()
      ->check(CLI::Range(1, 16));
  build->add_option("--scale", o->view_scale, "Multiply PLY/PCD view coordinates (1000 for metres)")
      ->capture_default_str()
      ->check(kPositive);
  build->add_option("-o,--output", o->out, "Library directory")->required();
  build->add_flag("--quiet,-q", o->quiet, "No progress display (it is shown only on a terminal)");
  build->callback([o, &exit_code] { exit_code = run_build(*o); });
  auto dir = std::make_shared<std::string>();
  CLI::App* info = lib->add_subcommand("info", "Print keyframes, features and memory of a library");
  info->add_option("library", *dir, "Library directory")->required();
  info->callback([dir, &exit_code] { exit_code = run_info(*dir); });
}

}  // namespace inspect3d::cli
