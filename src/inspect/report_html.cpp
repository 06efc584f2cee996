// report.html: one self-contained page (styles, SVG and a tiny self-check script inline,
// pictures as PNG data: URLs; nothing is fetched).
#include <sstream>

#include "inspect/report_internal.hpp"

namespace inspect3d::inspect {
namespace {
using report_detail::format_number;
using report_detail::html_escape;

constexpr const char* kStyle = R"(<style>
body{font-family:sans-serif;margin:24px;color:#222}
.verdict{font-size:30px;font-weight:bold;padding:16px;border-radius:6px;color:#fff}
.v-conforms{background:#1f8a3a}.v-does_not_conform{background:#c0262d}.v-undecided{background:#b07d00}
table{border-collapse:collapse;margin:8px 0}td,th{border:1px solid #ccc;padding:3px 7px;text-align:left}
th{background:#f0f0f0}.pictures{display:flex;flex-wrap:wrap;gap:10px}
figure{margin:0}figcaption{font-size:13px;text-align:center}.num{text-align:right}
</style>)";

/// Sets body data-* attributes once the page has loaded: images loaded / failed / uniform (all
/// pixels one colour). A headless browser's dumped DOM then shows whether the pictures work.
/// It never logs, so any console message from the page is an error.
constexpr const char* kSelfCheck = R"(<script>
window.addEventListener("load", function () {
  var imgs = document.images, loaded = 0, failed = 0, blank = 0;
  for (var i = 0; i < imgs.length; ++i) {
    var im = imgs[i];
    if (!im.complete || im.naturalWidth === 0) { ++failed; continue; }
    try {
      var c = document.createElement("canvas");
      c.width = im.naturalWidth; c.height = im.naturalHeight;
      var g = c.getContext("2d"); g.drawImage(im, 0, 0);
      var d = g.getImageData(0, 0, c.width, c.height).data, same = true;
      for (var k = 4; k < d.length && same; k += 4)
        same = d[k] === d[0] && d[k + 1] === d[1] && d[k + 2] === d[2] && d[k + 3] === d[3];
      ++loaded;
      if (same) { ++blank; im.setAttribute("data-blank", "1"); }
    } catch (e) { ++failed; }
  }
  var b = document.body;
  b.setAttribute("data-images-total", String(imgs.length));
  b.setAttribute("data-images-loaded", String(loaded));
  b.setAttribute("data-images-failed", String(failed));
  b.setAttribute("data-blank-images", String(blank));
  b.setAttribute("data-self-check", "done");
});
</script>)";

std::string verdict_text(Verdict v) {
  switch (v) {
    case Verdict::Conforms:
      return "Conforms";
    case Verdict::DoesNotConform:
      return "Does not conform";
    default:
      return "Undecided";
  }
}

std::string row(const std::string& key, const std::string& value) {
  return "<tr><th>" + html_escape(key) + "</th><td>" + html_escape(value) + "</td></tr>";
}

std::string band_text(const ToleranceBand& b) {
  std::string s = "[";  // appended piecewise: GCC 12 warns (-Wrestrict) on "[" + std::string
  s += format_number(b.lower_mm);
  s += ", ";
  s += format_number(b.upper_mm);
  return s + "] mm";
}

std::string summary_table(const InspectionResult& r, const InspectionReference& ref,
                          const InspectParams& p, const DeviationStatistics& s) {
  size_t ok = 0;
  for (const ViewInspection& v : r.views) ok += v.alignment.result.trustworthy() ? 1 : 0;
  std::ostringstream o;
  o << "<table class=\"summary\">" << row("reference", ref.kind + ": " + ref.source)
    << row("tolerance (default)", band_text(p.tolerance))
    << row("tolerance regions", std::to_string(p.regions.size()))
    << row("views aligned ok", std::to_string(ok) + " of " + std::to_string(r.views.size()))
    << row("views measured (alignment ok)", std::to_string(r.views_used))
    << row("alignment", reg::to_string(r.alignment))
    << row("coverage of the reference", format_number(100.0 * r.coverage) + " %")
    << row("view artefacts (not judged)", std::to_string(r.view_artefacts.size()))
    << row("defects", std::to_string(r.defects.size()))
    << row("points with a deviation", std::to_string(s.count) + " of " + std::to_string(s.points))
    << row("deviation mean / std / RMS", format_number(s.mean) + " / " + format_number(s.std) +
                                             " / " + format_number(s.rms) + " mm")
    << row("deviation min / 5 % / 50 % / 95 % / max",
           format_number(s.min) + " / " + format_number(s.q05) + " / " + format_number(s.q50) +
               " / " + format_number(s.q95) + " / " + format_number(s.max) + " mm")
    << row("within tolerance", format_number(100.0 * s.fraction_within) + " %")
    << row("wall time",
           format_number(r.wall_ms, 6) + " ms (" + format_number(r.views_per_second) + " views/s)")
    << "</table>";
  return o.str();
}

std::string views_table(const InspectionResult& r) {
  std::ostringstream o;
  o << "<table class=\"views\"><tr><th>#</th><th>name</th><th>status</th><th>reason</th>"
       "<th>method</th><th>keyframe</th><th>fitness</th><th>RMSE mm</th><th>condition</th>"
       "<th>rot. err. deg</th><th>transl. err. mm</th><th>points</th><th>matched</th>"
       "<th>defects</th><th>align ms</th><th>deviation ms</th></tr>";
  for (const ViewInspection& v : r.views) {
    const reg::RegistrationResult& a = v.alignment.result;
    o << "<tr class=\"view-row\"><td>" << v.index << "</td><td>" << html_escape(v.name)
      << "</td><td>" << reg::to_string(a.status) << "</td><td>" << html_escape(a.reason)
      << "</td><td>" << html_escape(v.alignment.method) << "</td><td>"
      << (v.alignment.keyframe_id >= 0 ? std::to_string(v.alignment.keyframe_id) : "")
      << "</td><td class=\"num\">" << format_number(a.fitness) << "</td><td class=\"num\">"
      << format_number(a.inlier_rmse_mm) << "</td><td class=\"num\">"
      << format_number(a.condition_ratio) << "</td><td class=\"num\">"
      << format_number(v.true_rotation_error_deg) << "</td><td class=\"num\">"
      << format_number(v.true_translation_error_mm) << "</td><td class=\"num\">" << v.points
      << "</td><td class=\"num\">" << v.matched << "</td><td class=\"num\">" << v.defects.size()
      << "</td><td class=\"num\">" << format_number(v.alignment.coarse_ms + v.alignment.fine_ms)
      << "</td><td class=\"num\">" << format_number(v.deviation_ms + v.defects_ms) << "</td></tr>";
  }
  return o.str() + "</table>";
}

std::string estimate_text(const Estimate& e, const char* unit) {
  return format_number(e.value) + " &plusmn; " + format_number(e.sigma) + " " + unit;
}

std::string list_text(const std::vector<int>& v) {
  std::string out;
  for (int x : v) out += (out.empty() ? "" : ", ") + std::to_string(x);
  return out;
}

std::string defects_table(const InspectionResult& r, const DeviationPainter& painter, int size) {
  std::ostringstream o;
  o << "<table class=\"defects\"><tr><th>close-up</th><th>id</th><th>kind</th><th>verdict</th>"
       "<th>peak</th><th>mean</th><th>area mm&sup2;</th><th>volume</th><th>centroid mm</th>"
       "<th>views</th><th>tolerance</th><th>region</th></tr>";
  for (const PartDefect& pd : r.defects) {
    const Defect& d = pd.defect;
    const std::string views = list_text(pd.views);
    o << "<tr class=\"defect-row\" id=\"defect-" << d.id << "\" data-verdict=\""
      << to_string(pd.verdict) << "\"><td><img width=\"" << size << "\" height=\"" << size
      << "\" alt=\"close-up of defect " << d.id << "\" src=\""
      << png_data_url(painter.closeup(pd, size)) << "\"></td><td>" << d.id << "</td><td>"
      << to_string(d.kind) << "</td><td>" << verdict_text(pd.verdict) << "</td><td>"
      << estimate_text(d.peak_deviation, "mm") << "</td><td>"
      << estimate_text(d.mean_deviation, "mm") << "</td><td class=\"num\">"
      << format_number(d.area_mm2) << "</td><td>" << estimate_text(d.volume_mm3, "mm&sup3;")
      << "</td><td>" << format_number(d.centroid.x()) << ", " << format_number(d.centroid.y())
      << ", " << format_number(d.centroid.z()) << "</td><td>" << views << "</td><td>"
      << band_text(pd.tolerance) << "</td><td>" << html_escape(pd.region) << "</td></tr>";
  }
  return o.str() + "</table>";
}

/// Defects that other trusted views contradict: listed for the record, not judged.
std::string artefacts_table(const InspectionResult& r) {
  if (r.view_artefacts.empty()) return "<p>None.</p>";
  std::ostringstream o;
  o << "<table class=\"artefacts\"><tr><th>id</th><th>kind</th><th>peak</th><th>area "
       "mm&sup2;</th><th>centroid mm</th><th>seen by views</th><th>contradicted by views</th>"
       "</tr>";
  for (const PartDefect& pd : r.view_artefacts) {
    const Defect& d = pd.defect;
    o << "<tr class=\"artefact-row\"><td>" << d.id << "</td><td>" << to_string(d.kind)
      << "</td><td>" << estimate_text(d.peak_deviation, "mm") << "</td><td class=\"num\">"
      << format_number(d.area_mm2) << "</td><td>" << format_number(d.centroid.x()) << ", "
      << format_number(d.centroid.y()) << ", " << format_number(d.centroid.z()) << "</td><td>"
      << list_text(pd.views) << "</td><td>" << list_text(pd.contradicting_views) << "</td></tr>";
  }
  return o.str() + "</table>";
}

std::string pictures(const DeviationPainter& painter, const ReportParams& report) {
  std::ostringstream o;
  o << "<div class=\"pictures\">";
  for (const Picture& pic : painter.overviews(report.sides, report.picture_size_px)) {
    o << "<figure><img class=\"overview\" width=\"" << pic.width << "\" height=\"" << pic.height
      << "\" alt=\"" << html_escape(pic.label) << "\" src=\"" << png_data_url(pic)
      << "\"><figcaption>" << html_escape(pic.label) << "</figcaption></figure>";
  }
  return o.str() + "</div>";
}

}  // namespace

std::string report_html(const InspectionResult& result, const InspectionReference& reference,
                        const InspectParams& params, const ReportParams& report) {
  if (report.histogram_bins < 4 || report.histogram_bins > 1000)
    throw input_error("report params", "histogram_bins",
                      std::to_string(report.histogram_bins) + " must be in 4..1000");
  const ColourMap colours = make_colour_map(params, report);
  const DeviationPainter painter(result, reference, params, colours);
  const DeviationStatistics stats = deviation_statistics(result.combined, params);
  const std::string title =
      report.title.empty() ? "Inspection of " + reference.source : report.title;
  const char* verdict = to_string(result.verdict.verdict);
  std::ostringstream o;
  o << "<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\"><title>"
    << html_escape(title) << "</title>" << kStyle << "</head><body>\n<h1>" << html_escape(title)
    << "</h1>\n<div class=\"verdict v-" << verdict << "\" id=\"verdict\" data-verdict=\"" << verdict
    << "\">" << verdict_text(result.verdict.verdict) << "</div>\n<p class=\"reason\">"
    << html_escape(result.verdict.reason) << "</p>\n<h2>Summary</h2>"
    << summary_table(result, reference, params, stats) << "\n<h2>Colour map</h2>"
    << report_detail::legend_svg(colours, params.tolerance)
    << "<p>Inside the tolerance band green, above it yellow to red, below it cyan to blue, "
       "saturated at &plusmn;"
    << format_number(colours.range_mm) << " mm. Tolerance regions use their own band.</p>"
    << "\n<h2>Pictures</h2>" << pictures(painter, report) << "\n<h2>Deviation histogram</h2>"
    << report_detail::histogram_svg(
           deviation_histogram(result.combined, colours.range_mm, report.histogram_bins), colours,
           params.tolerance)
    << "\n<h2>Views</h2>" << views_table(result) << "\n<h2>Defects</h2>"
    << defects_table(result, painter, report.closeup_size_px) << "\n<h2>View artefacts</h2>"
    << artefacts_table(result)
    << "\n<p class=\"footer\">Written by inspect3d; numbers in the reference frame, mm. Files: "
       "summary.json, defects.json, deviation.ply.</p>\n"
    << kSelfCheck << "\n</body></html>\n";
  return o.str();
}

}  // namespace inspect3d::inspect
