#pragma once
// Captures written by other systems: which image file holds which frame formula. Used by
// `inspect3d capture import` (docs/capture-format.md §4.3), which then fits the rig to the files
// (sl/rig_file.hpp) and writes the manifest (core/capture.hpp).
//
// The steps, each a function here so that tests can check them one by one:
//  1. every rig camera gets its files: a folder, or a glob on file names (CameraSource), listed
//     in natural order ("im2" before "im10");
//  2. order rules say which frame of the sequence (make_frames, projection order) the k-th file
//     of that order holds (frame_order);
//  3. the manifest lists the frames in file order (the loader accepts any permutation of the
//     sequence's frames) and every file of every camera is checked: the count, then, image by
//     image, that it decodes and has the same container depth as the others.
#include <filesystem>
#include <nlohmann/json_fwd.hpp>
#include <string>
#include <vector>

#include "inspect3d/core/capture.hpp"
#include "inspect3d/core/pattern.hpp"

namespace inspect3d {

/// Natural order of file names: runs of digits compare by their value ("im2" < "im10",
/// "frame_010" after "frame_9"), everything else byte by byte. Names equal in that sense (e.g.
/// "im1" and "im01") are ordered byte by byte, so the order is total and deterministic.
[[nodiscard]] bool natural_less(const std::string& a, const std::string& b);

/// File names that are taken as images when a folder is listed: .png, .jpg, .jpeg, .bmp, .tif,
/// .tiff (case-insensitive). TIFF is listed so that such a folder fails on the unreadable file
/// (named) instead of silently skipping frames.
[[nodiscard]] bool has_image_extension(const std::filesystem::path& name);

/// Where one camera's frames are, relative to the images folder:
///  - "" : the folder named like the camera (IMAGES_DIR/<camera>/), every image file in it;
///  - a folder: every image file in it;
///  - "[folder/]glob": the files of that folder whose names match the glob (fnmatch: * ? [..]);
///    the folder part is taken literally.
struct CameraSource {
  std::string camera;
  std::string pattern;
};

/// The files of `source` under `images_dir`, in natural order of their names. InputError naming
/// the folder or glob when the folder is missing or nothing matches.
[[nodiscard]] std::vector<std::filesystem::path> list_camera_files(
    const std::filesystem::path& images_dir, const CameraSource& source);

/// Sources when the user names none: one folder per camera when images_dir has a folder named
/// like every camera; else, for one camera, the image files of images_dir itself. InputError
/// naming images_dir and the cameras otherwise (the user must name them).
[[nodiscard]] std::vector<CameraSource> default_camera_sources(
    const std::filesystem::path& images_dir, const std::vector<std::string>& cameras);

/// "a,b,c" -> {"a", "b", "c"}; an empty item is an InputError naming `where`.
[[nodiscard]] std::vector<std::string> split_list(const std::string& text,
                                                  const std::string& where);

/// Order rules -> order[k] = index in `generated` of the frame that the k-th file holds.
/// `rules` is a JSON array (or an object with "order": array, or with "frames": an array of frame
/// objects as `inspect3d patterns` writes in sequence.json); each entry, in turn, takes frames
/// that no earlier entry took:
///  - a string: a glob on the frames' roles ("white", "gray x *", "*"); it takes every such frame,
///    in projection order;
///  - an integer: the frame with that index in projection order;
///  - an object: the frame with that formula (same_formula; roles ignored).
/// Empty rules = projection order. Every frame must be taken exactly once, and every entry must
/// take at least one frame: InputError naming `where`, the entry and the frames left otherwise.
[[nodiscard]] std::vector<int> frame_order(const std::vector<FrameSpec>& generated,
                                           const nlohmann::json& rules, const std::string& where);

/// One camera's files in natural order, and where they came from (for messages).
struct ImportedCamera {
  std::string camera;
  std::string source;  ///< the folder or glob, as the user would write it
  std::vector<std::filesystem::path> files;
};

/// The manifest of an imported capture with absolute file paths: `rig` as given (fit it to the
/// files with sl::rig_for_capture), frames in file order (generated[order[k]]), cameras in the
/// order of `cameras`. InputError naming the camera's source when its file count is not the
/// sequence's frame count.
[[nodiscard]] CaptureManifest imported_manifest(const Rig& rig, const SequenceSpec& sequence,
                                                const std::vector<int>& order,
                                                const std::vector<ImportedCamera>& cameras);

/// Decodes every frame of `m` (absolute paths): each must decode (InputError naming the file),
/// all of one camera must share one container depth (8 or 16 bit), and no value may exceed
/// 2^bit_depth - 1. Sets each camera's bit_depth: `bit_depth` when > 0 (8 for 8-bit files,
/// 10, 12 or 16 for 16-bit ones), else the container depth.
void check_frame_files(CaptureManifest& m, int bit_depth = 0);

/// `m` with every file path made relative to `capture_dir` (both made absolute and normal first),
/// as a manifest in that folder must list them.
[[nodiscard]] CaptureManifest with_paths_relative_to(CaptureManifest m,
                                                     const std::filesystem::path& capture_dir);

/// "gray_bit x bit 10 inverted, stripe 1 px", "sinusoid x period 114 px phase 2.0944 rad",
/// "constant 1": a frame's formula in words, for the import's table.
[[nodiscard]] std::string describe_formula(const FrameSpec& f);

}  // namespace inspect3d
