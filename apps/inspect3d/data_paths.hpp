#pragma once
// Where the CLI finds real data, in one place for every command and experiment:
//   * the shared data folder (meshes/stanford-bunny.obj, structured-light/..., thermography/...):
//     --data DIR, else $INSPECT3D_DATA, else the first <A>/shared/data for A the executable's
//     folder and each folder above it (the layout of a checkout with shared/ beside it, e.g.
//     /work/main/build/inspect3d -> /work/shared/data);
//   * the repository's capture manifests data/real/<set> (they point at
//     ../../../../shared/data): the checkout above the executable, else a checkout beside the
//     shared data folder.
// Nothing here depends on the working directory, so every command gives the same answer wherever
// it is run. find_data_folder is a pure function of its inputs; data_folder_for gathers them
// (the flag, the environment, /proc/self/exe) for a command.
#include <filesystem>
#include <string>
#include <vector>

#include "inspect3d/core/data_dir.hpp"  // kDataDirEnv

namespace inspect3d::cli {

struct DataFolder {
  std::filesystem::path dir;  ///< empty: none given and none found
  std::string source;         ///< how it was chosen: "--data", "INSPECT3D_DATA", "beside ..."
  /// Folders searched for shared/data when neither the flag nor the variable was set.
  std::vector<std::filesystem::path> searched;
};

/// `flag` when not empty, else `env` when not null or empty, else the first ancestor A of
/// `executable`'s folder (the folder itself first) with a directory A/shared/data.
[[nodiscard]] DataFolder find_data_folder(const std::string& flag, const char* env,
                                          const std::filesystem::path& executable);

/// The running program (/proc/self/exe; empty if it cannot be read).
[[nodiscard]] std::filesystem::path current_executable();

/// find_data_folder(flag, getenv(kDataDirEnv), current_executable()).
[[nodiscard]] DataFolder data_folder_for(const std::string& flag);

/// `relative` inside `data`. InputError for `who` (e.g. "simulate --scene bunny") naming the file
/// looked for, where it was looked for and how to name the folder, when it is not there.
[[nodiscard]] std::filesystem::path data_file(const DataFolder& data,
                                              const std::filesystem::path& relative,
                                              const std::string& who);

/// data/real/<set> of the repository (a directory holding manifest.json): the first ancestor of
/// `executable`'s folder that holds it, else a sibling of data.dir/../.. that does. InputError
/// for `who` naming what was looked for and where, when there is none.
[[nodiscard]] std::filesystem::path real_capture_dir(const DataFolder& data,
                                                     const std::filesystem::path& executable,
                                                     const std::string& set,
                                                     const std::string& who);

}  // namespace inspect3d::cli
