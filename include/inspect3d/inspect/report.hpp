#pragma once
// The outputs of `inspect3d inspect ... -o REPORT_DIR` (docs/inspection-report.md):
//   deviation.ply   the 360-degree deviation cloud (reference frame) with its scalar fields and
//                   per-vertex colours from the deviation colour map;
//   defects.json    one record per part defect;
//   summary.json    verdict, reference, per-view alignment table, deviation statistics, timings;
//   report.html     one self-contained page (pictures embedded as PNG data: URLs) for a person.
// Pictures are rendered with our Embree ray caster from the reference mesh, each hit coloured by
// the deviation of the nearest measured point; a cloud reference is drawn by splatting the
// measured points with a z-buffer instead.
#include <array>
#include <cstdint>
#include <filesystem>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "inspect3d/inspect/pipeline.hpp"

namespace inspect3d::inspect {

struct ReportParams {
  /// Deviation at which the colour map saturates (blue at -range, red at +range), mm.
  /// 0 = 2x the widest limit of the tolerance bands (default band and regions). Must exceed
  /// that widest limit (else the out-of-tolerance colours would have no room): InputError.
  double colour_range_mm = 0.0;
  int picture_size_px = 480;  ///< overview pictures, square, 16..4096
  /// Overview directions: 1..6 take front, right, back, left, top, bottom in that order; 7..14
  /// add the eight diagonal (isometric) corners.
  int sides = 6;
  int closeup_size_px = 240;         ///< one close-up per defect, square, 16..4096
  int histogram_bins = 60;           ///< over [-range, +range], plus under/overflow counts; 4..1000
  std::string title;                 ///< "" = "Inspection of <reference source>"
  nlohmann::json command_line_info;  ///< copied into summary.json "command_line" when not null
};

struct ReportFiles {
  std::filesystem::path ply, defects_json, summary_json, html;
};

/// Writes the four files into the existing directory `dir` (the CLI wraps this in core's
/// write_directory_atomically). Throws InputError for invalid params or an unwritable file.
ReportFiles write_report(const std::filesystem::path& dir, const InspectionResult& result,
                         const InspectionReference& reference, const InspectParams& params,
                         const ReportParams& report = {});

using Rgb = std::array<std::uint8_t, 3>;

/// The diverging colour map: inside the band green; above it yellow -> red (saturated at
/// +range_mm); below it cyan -> blue (saturated at -range_mm); no deviation (NaN) grey.
struct ColourMap {
  double range_mm = 0.2;
  static constexpr Rgb kInside{0, 170, 60};
  static constexpr Rgb kAboveStart{255, 215, 0}, kAboveEnd{200, 0, 0};
  static constexpr Rgb kBelowStart{0, 200, 230}, kBelowEnd{20, 30, 190};
  static constexpr Rgb kNoDeviation{150, 150, 150};

  /// Colour of deviation `d` (mm) judged against `band`. Linear in d between the limit and the
  /// range on either side; clamped beyond.
  [[nodiscard]] Rgb operator()(double d, const ToleranceBand& band) const;
};

/// The colour map for these params: range_mm = report.colour_range_mm, or its default.
/// InputError when the range is not finite or does not exceed the widest tolerance limit.
[[nodiscard]] ColourMap make_colour_map(const InspectParams& params, const ReportParams& report);

/// The band that applies at a reference-frame point: the first region whose box holds it, else
/// the default band. `region_name` gets the region's name ("" for the default band).
[[nodiscard]] const ToleranceBand& band_at(const InspectParams& params, const Eigen::Vector3d& p,
                                           std::string* region_name = nullptr);

/// Statistics of the "deviation" field of result.combined (valid points with a finite value).
/// Quantiles interpolate linearly between order statistics (Hyndman & Fan 1996, type 7, as
/// numpy's default). NaN everywhere (and count 0) when no point has a deviation.
struct DeviationStatistics {
  size_t points = 0;                                    ///< points of the cloud
  size_t count = 0;                                     ///< points with a deviation
  double mean = 0, std = 0, rms = 0, min = 0, max = 0;  ///< mm; std is the population std
  double q05 = 0, q50 = 0, q95 = 0;                     ///< mm
  double fraction_within = 0;  ///< of `count`, inside the band that applies at the point
  double mean_sigma = 0;       ///< mean of "deviation_sigma" over the same points (NaN if absent)
};
[[nodiscard]] DeviationStatistics deviation_statistics(const PointCloud& combined,
                                                       const InspectParams& params);

/// Histogram of the deviations over [-range, +range] in `bins` equal bins.
struct DeviationHistogram {
  double range_mm = 0;
  std::vector<size_t> counts;
  size_t below = 0, above = 0;  ///< outside [-range, +range]
};
[[nodiscard]] DeviationHistogram deviation_histogram(const PointCloud& combined, double range_mm,
                                                     int bins);

/// summary.json / defects.json as values (non-finite numbers written as null).
[[nodiscard]] nlohmann::json summary_json(const InspectionResult& result,
                                          const InspectionReference& reference,
                                          const InspectParams& params,
                                          const ReportParams& report = {});
[[nodiscard]] nlohmann::json defects_json(const InspectionResult& result);

/// result.combined with per-vertex colours from the colour map (fields kept) — deviation.ply.
[[nodiscard]] PointCloud coloured_deviation_cloud(const InspectionResult& result,
                                                  const InspectParams& params,
                                                  const ColourMap& colours);

/// An RGB picture, row-major, top row first.
struct Picture {
  int width = 0, height = 0;
  std::vector<Rgb> pixels;
  std::string label;                ///< e.g. "front (from -y)"
  std::vector<int> marked_defects;  ///< defect ids drawn on it
  [[nodiscard]] const Rgb& at(int x, int y) const { return pixels[size_t(y) * width + x]; }
};

/// An orthographic camera: it looks along `direction` (unit) at `centre`; `up` (unit, not
/// parallel to direction) is the picture's up; the picture spans 2 half_width_mm on each side;
/// rays start near_mm before the centre, so closer geometry does not hide a close-up.
struct OrthoView {
  Eigen::Vector3d centre = Eigen::Vector3d::Zero();
  Eigen::Vector3d direction = -Eigen::Vector3d::UnitZ();
  Eigen::Vector3d up = Eigen::Vector3d::UnitY();
  double half_width_mm = 10.0;
  double near_mm = 1e3;
  /// Pixel (x, y) of a reference-frame point, (0,0) = centre of the top-left pixel.
  [[nodiscard]] Eigen::Vector2d project(const Eigen::Vector3d& p, int size_px) const;
};

/// Renders pictures of the colour-mapped part: ray-cast from the reference mesh when there is
/// one, else splatted from result.combined. Build once, render many (thread-safe renders).
class DeviationPainter {
 public:
  DeviationPainter(const InspectionResult& result, const InspectionReference& reference,
                   const InspectParams& params, const ColourMap& colours);
  ~DeviationPainter();
  DeviationPainter(const DeviationPainter&) = delete;
  DeviationPainter& operator=(const DeviationPainter&) = delete;

  [[nodiscard]] Picture render(const OrthoView& view, int size_px) const;
  /// The `sides` overview pictures with visible defects circled and numbered.
  [[nodiscard]] std::vector<Picture> overviews(int sides, int size_px) const;
  /// A close-up aimed at the defect's centroid along its estimated surface normal, outlined.
  [[nodiscard]] Picture closeup(const PartDefect& defect, int size_px) const;
  /// The camera overviews(sides, ...)[k] uses.
  [[nodiscard]] OrthoView overview_view(int k) const;
  [[nodiscard]] double point_spacing_mm() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

/// PNG bytes of a picture (OpenCV imencode) and its base64 data: URL.
[[nodiscard]] std::vector<std::uint8_t> encode_png(const Picture& picture);
[[nodiscard]] std::string png_data_url(const Picture& picture);
[[nodiscard]] std::string base64(const std::vector<std::uint8_t>& bytes);

/// report.html as text. Pictures are rendered here.
[[nodiscard]] std::string report_html(const InspectionResult& result,
                                      const InspectionReference& reference,
                                      const InspectParams& params, const ReportParams& report = {});

}  // namespace inspect3d::inspect
