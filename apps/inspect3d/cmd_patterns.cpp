// inspect3d patterns: writes the projector frames of a sequence as 8-bit PNGs for a real projector.
#include <algorithm>
#include <filesystem>
#include <iostream>
#include <nlohmann/json.hpp>

#include "commands.hpp"
#include "flag_checks.hpp"
#include "inspect3d/core/atomic_file.hpp"
#include "inspect3d/core/capture_import.hpp"
#include "inspect3d/core/error.hpp"
#include "inspect3d/core/image_io.hpp"
#include "inspect3d/core/pattern.hpp"
#include "sequence_arg.hpp"

namespace inspect3d::cli {

namespace fs = std::filesystem;

namespace {
struct PatternsOptions {
  std::string sequence = "gray_phase";
  int width = 640;
  int height = 480;
  int bits = 8;
  std::string out = "patterns";
  std::string axes;  // "x", "y", "x,y", "y,x"; "" = the sequence's (a family name: x)
};

// --axes: the coded axes in frame order, replacing the sequence's.
std::vector<Axis> parse_axes(const std::string& text) {
  std::vector<Axis> out;
  for (const std::string& a : split_list(text, "--axes")) {
    if (a != "x" && a != "y")
      throw input_error("--axes", "",
                        "'" + a +
                            "' is no axis (x: vertical stripes, projector columns; y: "
                            "horizontal stripes, rows)");
    const Axis axis = a == "x" ? Axis::X : Axis::Y;
    if (std::find(out.begin(), out.end(), axis) != out.end())
      throw input_error("--axes", "", "axis " + a + " given twice in '" + text + "'");
    out.push_back(axis);
  }
  return out;
}

int run_patterns(const PatternsOptions& o) {
  check_output_path(o.out, OutputKind::Directory, {o.sequence});  // --sequence may be a file
  SequenceSpec spec = sequence_from_arg(o.sequence, o.width, o.height);
  if (!o.axes.empty()) spec.axes = parse_axes(o.axes);
  const std::vector<FrameSpec> frames = make_frames(spec);
  write_directory_atomically(o.out, [&](const fs::path& dir) {
    nlohmann::json index = {{"sequence", sequence_to_json(spec)},
                            {"frames", nlohmann::json::array()}};
    for (size_t i = 0; i < frames.size(); ++i) {
      const ImageF img =
          render_frame(frames[i], spec.projector_width, spec.projector_height, o.bits);
      ImageU8 out(img.width, img.height);
      for (size_t k = 0; k < img.size(); ++k)
        out.pixels[k] =
            static_cast<uint8_t>(std::lround(std::clamp(img.pixels[k], 0.0f, 1.0f) * 255.0f));
      char name[48];
      std::snprintf(name, sizeof name, "pattern_%03zu.png", i);
      write_png(dir / name, out);
      nlohmann::json fj = frame_to_json(frames[i]);
      fj["file"] = name;
      index["frames"].push_back(fj);
    }
    write_text_file(dir / "sequence.json", index.dump(2) + "\n");
  });
  std::cout << "wrote " << frames.size() << " " << spec.projector_width << "x"
            << spec.projector_height << " frames of '" << spec.family << "' to " << o.out
            << "/ (pattern_NNN.png, sequence.json)\n";
  return 0;
}
}  // namespace

void add_patterns_command(CLI::App& app, int& exit_code) {
  auto o = std::make_shared<PatternsOptions>();
  CLI::App* sub =
      app.add_subcommand("patterns", "Write the projector frames of a pattern sequence as PNGs");
  sub->add_option("--sequence,-s", o->sequence, kSequenceHelp)->capture_default_str();
  sub->add_option("--width", o->width, "Projector width, px")
      ->capture_default_str()
      ->check(kPositive);
  sub->add_option("--height", o->height, "Projector height, px")
      ->capture_default_str()
      ->check(kPositive);
  sub->add_option("--axes", o->axes,
                  "Coded axes in frame order: x (vertical stripes, projector columns), y "
                  "(horizontal stripes, rows), x,y or y,x; replaces the sequence's (default: "
                  "the sequence file's, else x)");
  sub->add_option("--bits", o->bits, "Quantization of the sinusoids before 8-bit output")
      ->capture_default_str()
      ->check(CLI::Range(1, 8));
  sub->add_option("-o,--output", o->out,
                  "Output directory: new, empty, or one inspect3d wrote (replaced atomically)")
      ->capture_default_str();
  sub->callback([o, &exit_code] { exit_code = run_patterns(*o); });
}

}  // namespace inspect3d::cli
