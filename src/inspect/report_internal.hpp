#pragma once
// Helpers shared by the report_*.cpp files (not part of the public API).
#include <nlohmann/json.hpp>
#include <string>

#include "inspect3d/inspect/report.hpp"

namespace inspect3d::inspect::report_detail {

inline constexpr int kSchemaVersion = 1;

/// A number, or null when it is not finite (JSON has no NaN).
[[nodiscard]] nlohmann::json number(double v);
/// Every non-finite number in `j` replaced by null (recursively).
[[nodiscard]] nlohmann::json without_non_finite(nlohmann::json j);
/// Text for writing: invalid UTF-8 in names is replaced, not thrown on.
[[nodiscard]] std::string dump(const nlohmann::json& j);

[[nodiscard]] nlohmann::json band_json(const ToleranceBand& band);

/// Escapes & < > " ' for HTML text and attribute values.
[[nodiscard]] std::string html_escape(const std::string& s);
/// A number as short text ("%.*g"), "n/a" when not finite.
[[nodiscard]] std::string format_number(double v, int digits = 4);

/// Inline SVG: the colour legend for the default band.
[[nodiscard]] std::string legend_svg(const ColourMap& colours, const ToleranceBand& band);
/// Inline SVG: the deviation histogram with the band's limits drawn.
[[nodiscard]] std::string histogram_svg(const DeviationHistogram& hist, const ColourMap& colours,
                                        const ToleranceBand& band);

}  // namespace inspect3d::inspect::report_detail
