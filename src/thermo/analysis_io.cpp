#include "inspect3d/thermo/analysis_io.hpp"

#include <algorithm>
#include <cmath>

#include "inspect3d/core/atomic_file.hpp"
#include "inspect3d/core/image_io.hpp"

namespace inspect3d::thermo {
namespace {

using nlohmann::json;

json number_or_null(double v) { return std::isfinite(v) ? json(v) : json(nullptr); }

json flaw_json(const FlawReport& r, int id, double pixel_mm) {
  const Flaw& f = r.flaw;
  json j = {{"id", id},
            {"bounds_px",
             {{"x_min", f.x_min}, {"y_min", f.y_min}, {"x_max", f.x_max}, {"y_max", f.y_max}}},
            {"area_px", f.area_px},
            {"centroid_px", {f.centroid_x, f.centroid_y}},
            {"mean_contrast", f.mean_contrast},
            {"peak_contrast", f.peak_contrast},
            {"blind_frequency_hz", r.blind.found ? json(r.blind.frequency_hz) : json(nullptr)},
            {"depth_mm", number_or_null(r.depth_mm)},
            {"depth_note", r.depth_note}};
  if (pixel_mm > 0.0) j["area_mm2"] = f.area_px * pixel_mm * pixel_mm;
  return j;
}

/// 16-bit PNG spanning the map's range: value = offset + scale * DN.
json write_scaled_png(const std::filesystem::path& path, const ImageF& img) {
  const auto [lo, hi] = std::minmax_element(img.pixels.begin(), img.pixels.end());
  const double offset = *lo, span = static_cast<double>(*hi) - *lo;
  const double scale = span > 0.0 ? span / 65535.0 : 1.0;
  ImageU16 out(img.width, img.height);
  for (size_t i = 0; i < img.pixels.size(); ++i)
    out.pixels[i] = static_cast<std::uint16_t>(
        std::clamp(std::lround((img.pixels[i] - offset) / scale), 0L, 65535L));
  write_png(path, out);
  return {{"file", path.filename().string()}, {"offset", offset}, {"scale", scale}};
}

ImageU8 label_image(const Analysis& a) {
  ImageU8 labels(a.contrast.width, a.contrast.height, 0);
  const size_t n = std::min<size_t>(a.flaws.size(), 255);
  for (size_t k = 0; k < n; ++k)
    for (size_t i = 0; i < labels.pixels.size(); ++i)
      if (a.flaws[k].flaw.mask.pixels[i]) labels.pixels[i] = static_cast<std::uint8_t>(k + 1);
  return labels;
}

}  // namespace

json analysis_json(const Analysis& a, const std::string& input, double pixel_mm,
                   const json& images) {
  json flaws = json::array();
  for (size_t k = 0; k < a.flaws.size(); ++k)
    flaws.push_back(flaw_json(a.flaws[k], static_cast<int>(k + 1), pixel_mm));
  return {{"input", input},
          {"method", to_string(a.method)},
          {"step_heating_differentiated", a.differentiated},
          {"map", {{"index", a.map_index}, {"what", a.map_what}}},
          {"noise_sigma", a.noise_sigma},
          {"threshold", a.segmentation.threshold},
          {"status", a.flaws.empty() ? "no flaws" : "flaws found"},
          {"reason", a.segmentation.reason},
          {"pixel_mm", pixel_mm},
          {"flaws", flaws},
          {"blind_frequency_bins_hz", a.frequencies_hz},
          {"images", images}};
}

void write_analysis(const std::filesystem::path& dir, const Analysis& a,
                    const std::filesystem::path& input, double pixel_mm) {
  check_output_path(dir, OutputKind::Directory, {input});
  write_directory_atomically(dir, [&](const std::filesystem::path& tmp) {
    json images = json::array();
    for (const NamedImage& m : a.images) {
      json j = write_scaled_png(tmp / (m.name + ".png"), m.image);
      j["what"] = m.what;
      images.push_back(j);
    }
    json contrast = write_scaled_png(tmp / "contrast.png", a.contrast);
    contrast["what"] = "segmented map minus background: " + a.map_what;
    images.push_back(contrast);
    write_npy(tmp / "contrast.npy", a.contrast.pixels,
              {static_cast<size_t>(a.contrast.height), static_cast<size_t>(a.contrast.width)});
    write_png(tmp / "flaws_mask.png", label_image(a));
    write_text_file(tmp / "flaws.json",
                    analysis_json(a, input.string(), pixel_mm, images).dump(2) + "\n");
  });
}

}  // namespace inspect3d::thermo
