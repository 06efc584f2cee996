// write_report: the four files of an inspection report (docs/inspection-report.md).
#include "inspect3d/inspect/report.hpp"

#include "inspect/report_internal.hpp"
#include "inspect3d/core/atomic_file.hpp"
#include "inspect3d/core/error.hpp"
#include "inspect3d/core/ply.hpp"

namespace inspect3d::inspect {

ReportFiles write_report(const std::filesystem::path& dir, const InspectionResult& result,
                         const InspectionReference& reference, const InspectParams& params,
                         const ReportParams& report) {
  if (!std::filesystem::is_directory(dir))
    throw input_error(dir.string(), "report directory", "does not exist or is not a directory");
  // Everything that can fail on the data is computed before the first file is written.
  const ColourMap colours = make_colour_map(params, report);
  const std::string summary = report_detail::dump(summary_json(result, reference, params, report));
  const std::string defects = report_detail::dump(defects_json(result));
  const std::string html = report_html(result, reference, params, report);
  ReportFiles files{dir / "deviation.ply", dir / "defects.json", dir / "summary.json",
                    dir / "report.html"};
  write_ply(files.ply, coloured_deviation_cloud(result, params, colours));
  write_text_file(files.defects_json, defects);
  write_text_file(files.summary_json, summary);
  write_text_file(files.html, html);
  return files;
}

}  // namespace inspect3d::inspect
