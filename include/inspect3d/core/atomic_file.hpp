#pragma once
// Outputs are written under a temporary name and renamed when complete, so an error never leaves
// a half-written file or directory behind; and an output never destroys what the user had: every
// writer here applies the output-path policy of check_output_path() first.
#include <filesystem>
#include <functional>
#include <string>
#include <vector>

namespace inspect3d {

enum class OutputKind { File, Directory };

/// Marker file that every output directory gets (docs/capture-format.md §4): a non-empty
/// directory is replaced only when it holds this file, i.e. when inspect3d wrote it.
inline constexpr const char kOutputMarker[] = ".inspect3d-output";

/// The output-path policy. Throws InputError naming `path` (and what to do instead) when `path`
///  - is empty, or cannot be resolved (a symbolic-link loop, an unreadable component);
///  - resolves (symbolic links and `..` followed) to the working directory or one of its
///    parents (`.`, `..`, `./sub/..`, a link to the working directory);
///  - resolves to one of `inputs` or to a parent of one (inputs that do not exist are ignored);
///  - has no existing parent directory;
///  - File: exists and is not a regular file (a directory is never replaced by a file);
///  - Directory: exists and is a symbolic link or not a directory (a file is never replaced by a
///    directory), or is a non-empty directory without the kOutputMarker file.
/// Touches nothing. Returns the absolute location that will be written: the parent directory with
/// its links resolved, and the last component as given (a link there is replaced, not followed).
std::filesystem::path check_output_path(const std::filesystem::path& path, OutputKind kind,
                                        const std::vector<std::filesystem::path>& inputs = {});

using OutputWriter = std::function<void(const std::filesystem::path&)>;

/// Checks `path` as a File output, calls write(tmp_path), then renames tmp_path to `path`. On
/// exception the temporary is removed and the exception propagates; std::filesystem errors
/// become InputError naming `path`.
void write_atomically(const std::filesystem::path& path, const OutputWriter& write);

/// Same for a directory: checks `dir` as a Directory output, write(tmp_dir) fills a fresh sibling
/// directory, which gets the kOutputMarker file and then replaces `dir` (an existing, marked
/// `dir` is set aside only once the new one is complete, and restored if the swap fails).
void write_directory_atomically(const std::filesystem::path& dir, const OutputWriter& write);

/// One file of a multi-file output.
struct OutputFile {
  std::filesystem::path path;
  OutputWriter write;  ///< fills the temporary path it is given
};

/// All or none: checks every path (a path named twice is refused), writes every file to a
/// temporary, then renames them into place in order. When a write fails nothing is renamed; when
/// the n-th rename fails the n-1 files already in place are rolled back (each previous file
/// restored, or the new one removed where there was none).
void write_files_atomically(const std::vector<OutputFile>& files);

/// Writes text to a file atomically.
void write_text_file(const std::filesystem::path& path, const std::string& text);
/// Reads a whole file; throws InputError naming it when missing or unreadable.
[[nodiscard]] std::string read_text_file(const std::filesystem::path& path);

}  // namespace inspect3d
