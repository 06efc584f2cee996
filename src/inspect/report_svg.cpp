// Inline SVG for report.html: the colour legend and the deviation histogram, plus the text
// helpers the HTML needs.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <sstream>

#include "inspect/report_internal.hpp"

namespace inspect3d::inspect::report_detail {
namespace {

std::string css(const Rgb& c) {
  char buf[16];
  std::snprintf(buf, sizeof buf, "#%02x%02x%02x", c[0], c[1], c[2]);
  return buf;
}

/// x in [x0, x0 + width] of deviation d in [-range, range].
double to_x(double d, double range, double x0, double width) {
  return x0 + (d + range) / (2.0 * range) * width;
}

}  // namespace

std::string html_escape(const std::string& s) {
  std::string out;
  out.reserve(s.size());
  for (char c : s) {
    switch (c) {
      case '&':
        out += "&amp;";
        break;
      case '<':
        out += "&lt;";
        break;
      case '>':
        out += "&gt;";
        break;
      case '"':
        out += "&quot;";
        break;
      case '\'':
        out += "&#39;";
        break;
      default:
        out += c;
    }
  }
  return out;
}

std::string format_number(double v, int digits) {
  if (!std::isfinite(v)) return "n/a";
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.*g", digits, v);
  return buf;
}

std::string legend_svg(const ColourMap& colours, const ToleranceBand& band) {
  constexpr double kX0 = 20, kWidth = 440, kBarY = 10, kBarH = 22;
  constexpr int kSteps = 220;
  const double r = colours.range_mm;
  std::ostringstream s;
  s << "<svg class=\"legend\" xmlns=\"http://www.w3.org/2000/svg\" width=\"480\" height=\"64\" "
       "role=\"img\" aria-label=\"colour legend\">";
  for (int i = 0; i < kSteps; ++i) {  // thin rectangles sampled at their centres
    const double d = -r + (i + 0.5) * 2.0 * r / kSteps;
    s << "<rect x=\"" << kX0 + i * kWidth / kSteps << "\" y=\"" << kBarY << "\" width=\""
      << kWidth / kSteps + 0.3 << "\" height=\"" << kBarH << "\" fill=\"" << css(colours(d, band))
      << "\"/>";
  }
  const double ticks[] = {-r, band.lower_mm, 0.0, band.upper_mm, r};
  for (double t : ticks) {
    const double x = to_x(t, r, kX0, kWidth);
    s << "<line x1=\"" << x << "\" x2=\"" << x << "\" y1=\"" << kBarY << "\" y2=\""
      << kBarY + kBarH + 5 << "\" stroke=\"#000\"/>"
      << "<text x=\"" << x << "\" y=\"" << kBarY + kBarH + 18
      << "\" font-size=\"11\" text-anchor=\"middle\">" << format_number(t, 3) << "</text>";
  }
  s << "<text x=\"" << kX0 + kWidth << "\" y=\"62\" font-size=\"10\" text-anchor=\"end\">mm; "
    << "grey = no deviation</text></svg>";
  return s.str();
}

std::string histogram_svg(const DeviationHistogram& hist, const ColourMap& colours,
                          const ToleranceBand& band) {
  constexpr double kX0 = 50, kWidth = 600, kY0 = 10, kHeight = 200;
  const double r = hist.range_mm;
  const size_t peak =
      std::max<size_t>(1, *std::max_element(hist.counts.begin(), hist.counts.end()));
  const double bin_w = kWidth / double(hist.counts.size());
  std::ostringstream s;
  s << "<svg class=\"histogram\" xmlns=\"http://www.w3.org/2000/svg\" width=\"680\" "
       "height=\"260\" role=\"img\" aria-label=\"deviation histogram\">"
    << "<rect x=\"" << kX0 << "\" y=\"" << kY0 << "\" width=\"" << kWidth << "\" height=\""
    << kHeight << "\" fill=\"#fafafa\" stroke=\"#999\"/>";
  for (size_t b = 0; b < hist.counts.size(); ++b) {
    const double h = kHeight * double(hist.counts[b]) / double(peak);
    const double centre = -r + (double(b) + 0.5) * 2.0 * r / double(hist.counts.size());
    s << "<rect x=\"" << kX0 + double(b) * bin_w << "\" y=\"" << kY0 + kHeight - h << "\" width=\""
      << bin_w << "\" height=\"" << h << "\" fill=\"" << css(colours(centre, band)) << "\"><title>"
      << hist.counts[b] << "</title></rect>";
  }
  for (double limit : {band.lower_mm, band.upper_mm}) {
    const double x = to_x(std::clamp(limit, -r, r), r, kX0, kWidth);
    s << "<line class=\"limit\" x1=\"" << x << "\" x2=\"" << x << "\" y1=\"" << kY0 << "\" y2=\""
      << kY0 + kHeight << "\" stroke=\"#000\" stroke-dasharray=\"4 3\"/>";
  }
  for (double t : {-r, -r / 2, 0.0, r / 2, r}) {
    s << "<text x=\"" << to_x(t, r, kX0, kWidth) << "\" y=\"" << kY0 + kHeight + 16
      << "\" font-size=\"11\" text-anchor=\"middle\">" << format_number(t, 3) << "</text>";
  }
  s << "<text x=\"" << kX0 << "\" y=\"" << kY0 + kHeight + 34 << "\" font-size=\"11\">"
    << "deviation, mm (dashed: tolerance limits); peak bin " << peak << " points; " << hist.below
    << " below -" << format_number(r, 3) << ", " << hist.above << " above +" << format_number(r, 3)
    << "</text></svg>";
  return s.str();
}

}  // namespace inspect3d::inspect::report_detail
