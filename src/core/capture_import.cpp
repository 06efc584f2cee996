// Capture import (core/capture_import.hpp): the files of each camera, in natural order, and the
// manifest that lists them with their frame formulas.
#include "inspect3d/core/capture_import.hpp"

#include <fnmatch.h>

#include <algorithm>
#include <cctype>
#include <nlohmann/json.hpp>

#include "inspect3d/core/error.hpp"
#include "inspect3d/core/format.hpp"
#include "inspect3d/core/image_io.hpp"

namespace inspect3d {

namespace fs = std::filesystem;

namespace {

bool is_digit(char c) { return std::isdigit(static_cast<unsigned char>(c)) != 0; }

// End of the digit run that starts at `i`.
size_t digits_end(const std::string& s, size_t i) {
  while (i < s.size() && is_digit(s[i])) ++i;
  return i;
}

// -1, 0, 1: the digit runs s[i, ie) and t[j, je) by value (leading zeros skipped, no overflow).
int compare_numbers(const std::string& s, size_t i, size_t ie, const std::string& t, size_t j,
                    size_t je) {
  while (i + 1 < ie && s[i] == '0') ++i;
  while (j + 1 < je && t[j] == '0') ++j;
  if (ie - i != je - j) return ie - i < je - j ? -1 : 1;
  const int c = s.compare(i, ie - i, t, j, je - j);
  return c < 0 ? -1 : (c > 0 ? 1 : 0);
}

std::string lower(std::string s) {
  std::transform(s.begin(), s.end(), s.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return s;
}

bool hidden(const std::string& name) { return !name.empty() && name[0] == '.'; }

// Regular files (links followed) of `dir` whose names `keep` accepts, in natural order.
template <class Keep>
std::vector<fs::path> files_in(const fs::path& dir, Keep keep) {
  std::vector<std::string> names;
  std::error_code ec;
  for (const fs::directory_entry& e : fs::directory_iterator(dir, ec)) {
    const std::string name = e.path().filename().string();
    if (!hidden(name) && e.is_regular_file(ec) && keep(name)) names.push_back(name);
  }
  if (ec) throw input_error(dir.string(), "", "cannot list the folder: " + ec.message());
  std::sort(names.begin(), names.end(), natural_less);
  std::vector<fs::path> out;
  for (const std::string& n : names) out.push_back(dir / n);
  return out;
}

std::string count_text(size_t n, const char* what) {
  return std::to_string(n) + " " + what + (n == 1 ? "" : "s");
}

}  // namespace

bool natural_less(const std::string& a, const std::string& b) {
  size_t i = 0, j = 0;
  while (i < a.size() && j < b.size()) {
    if (is_digit(a[i]) && is_digit(b[j])) {
      const size_t ie = digits_end(a, i), je = digits_end(b, j);
      if (const int c = compare_numbers(a, i, ie, b, j, je); c != 0) return c < 0;
      i = ie;
      j = je;
      continue;
    }
    if (a[i] != b[j]) return static_cast<unsigned char>(a[i]) < static_cast<unsigned char>(b[j]);
    ++i;
    ++j;
  }
  if ((i < a.size()) != (j < b.size())) return j < b.size();  // a prefix of the other
  return a < b;  // equal as numbers ("im1", "im01"): byte order decides
}

bool has_image_extension(const fs::path& name) {
  const std::string ext = lower(name.extension().string());
  return ext == ".png" || ext == ".jpg" || ext == ".jpeg" || ext == ".bmp" || ext == ".tif" ||
         ext == ".tiff";
}

std::vector<fs::path> list_camera_files(const fs::path& images_dir, const CameraSource& source) {
  if (!fs::is_directory(images_dir))
    throw input_error(images_dir.string(), "", "images folder does not exist");
  const std::string pattern = source.pattern.empty() ? source.camera : source.pattern;
  const fs::path whole = images_dir / pattern;
  std::vector<fs::path> files;
  std::string what;
  if (fs::is_directory(whole)) {
    files = files_in(whole, [](const std::string& n) { return has_image_extension(n); });
    what = "image file (.png, .jpg, .jpeg, .bmp)";
  } else {
    const fs::path rel(pattern);
    const fs::path dir = images_dir / rel.parent_path();
    if (!fs::is_directory(dir))
      throw input_error(whole.string(), "camera \"" + source.camera + "\"",
                        "no such folder" + std::string(source.pattern.empty()
                                                           ? " (one folder per camera expected)"
                                                           : " (nor a folder for the glob)"));
    const std::string glob = rel.filename().string();
    files = files_in(dir, [&](const std::string& n) {
      return fnmatch(glob.c_str(), n.c_str(), FNM_PERIOD) == 0;
    });
    what = "file matching the glob";
  }
  if (files.empty())
    throw input_error(whole.string(), "camera \"" + source.camera + "\"", "has no " + what);
  return files;
}

std::vector<CameraSource> default_camera_sources(const fs::path& images_dir,
                                                 const std::vector<std::string>& cameras) {
  if (!fs::is_directory(images_dir))
    throw input_error(images_dir.string(), "", "images folder does not exist");
  std::vector<CameraSource> out;
  std::string missing, names;
  for (const std::string& c : cameras) {
    names += (names.empty() ? "" : ", ") + c;
    if (fs::is_directory(images_dir / c))
      out.push_back({c, ""});
    else
      missing += (missing.empty() ? "" : ", ") + c + "/";
  }
  if (missing.empty()) return out;
  if (cameras.size() == 1) return {{cameras[0], "."}};
  throw input_error(images_dir.string(), "",
                    "the rig has cameras " + names + " but the folder has no subfolder " + missing +
                        ": name each camera's folder or files with --camera NAME=" +
                        "FOLDER or --camera NAME='GLOB'");
}

CaptureManifest imported_manifest(const Rig& rig, const SequenceSpec& sequence,
                                  const std::vector<int>& order,
                                  const std::vector<ImportedCamera>& cameras) {
  const std::vector<FrameSpec> generated = make_frames(sequence);
  CaptureManifest m;
  m.rig = rig;
  m.sequence = sequence;
  for (int i : order) m.frames.push_back(generated.at(static_cast<size_t>(i)));
  for (const ImportedCamera& c : cameras) {
    if (c.files.size() != generated.size())
      throw input_error(c.source, "camera \"" + c.camera + "\"",
                        count_text(c.files.size(), "frame file") + " (" +
                            c.files.front().filename().string() + " .. " +
                            c.files.back().filename().string() + ") but the sequence has " +
                            count_text(generated.size(), "frame"));
    CameraFrames cf;
    cf.camera = c.camera;
    for (const fs::path& f : c.files)
      cf.files.push_back(fs::absolute(f).lexically_normal().string());
    m.cameras.push_back(cf);
  }
  return m;
}

void check_frame_files(CaptureManifest& m, int bit_depth) {
  for (CameraFrames& c : m.cameras) {
    int container = 0;
    float peak = 0.0f;
    for (const std::string& name : c.files) {
      const GrayImageFile img = read_gray_image(name);  // InputError naming the file
      if (container != 0 && img.file_bits != container)
        throw input_error(name, "",
                          std::to_string(img.file_bits) +
                              "-bit file, but the camera's first "
                              "frame " +
                              c.files.front() + " is " + std::to_string(container) + "-bit");
      container = img.file_bits;
      for (float v : img.values.pixels) peak = std::max(peak, v);
    }
    c.bit_depth = bit_depth > 0 ? bit_depth : container;
    if ((container == 8) != (c.bit_depth == 8))
      throw input_error(c.files.front(), "bit_depth",
                        std::to_string(container) + "-bit files cannot hold bit depth " +
                            std::to_string(c.bit_depth) + " (8-bit files: 8; 16-bit: 10, 12, 16)");
    if (peak > static_cast<float>((1 << c.bit_depth) - 1))
      throw input_error(c.files.front(), "bit_depth",
                        "camera \"" + c.camera + "\" has a value " +
                            std::to_string(static_cast<int>(peak)) + " above bit depth " +
                            std::to_string(c.bit_depth));
  }
}

CaptureManifest with_paths_relative_to(CaptureManifest m, const fs::path& capture_dir) {
  const fs::path base = fs::weakly_canonical(fs::absolute(capture_dir));
  for (CameraFrames& c : m.cameras)
    for (std::string& f : c.files)
      f = fs::weakly_canonical(fs::absolute(f)).lexically_relative(base).string();
  return m;
}

std::string describe_formula(const FrameSpec& f) {
  const std::string axis = f.axis == Axis::X ? "x" : "y";
  const std::string inv = f.inverted ? ", inverted" : "";
  switch (f.kind) {
    case FrameSpec::Kind::Constant:
      return "constant " + format_number(f.level) + (f.role.empty() ? "" : " (" + f.role + ")") +
             inv;
    case FrameSpec::Kind::Sinusoid:
      return "sinusoid " + axis + " period " + format_number(f.period_px) + " px phase " +
             format_number(f.phase_rad, 5) + " rad" + inv;
    case FrameSpec::Kind::GrayBit:
      return "gray_bit " + axis + " bit " + std::to_string(f.bit) + inv + ", stripe " +
             format_number(f.stripe_px) + " px" +
             (f.offset_px != 0.0 ? ", edges offset " + format_number(f.offset_px) + " px" : "");
    case FrameSpec::Kind::BinaryStrips:
      return "binary_strips " + axis + " width " + format_number(f.width_px) + " px shift " +
             format_number(f.shift_px) + " px" + inv;
    case FrameSpec::Kind::Lines:
      return "lines " + axis + " period " + format_number(f.period_px) + " px width " +
             format_number(f.width_px) + " px shift " + format_number(f.shift_px) + " px" + inv;
  }
  return "?";
}

}  // namespace inspect3d
