#pragma once
// Flag validators with readable messages. CLI11's NonNegativeNumber / PositiveNumber are ranges
// up to DBL_MAX, and their message prints that bound as a 309-digit number.
#include <CLI/CLI.hpp>
#include <string>

namespace inspect3d::cli {

namespace detail {
inline CLI::Validator lower_bound_check(bool strict, const std::string& name) {
  const std::string bound = strict ? "> 0" : ">= 0";
  return CLI::Validator(
      [strict, bound](std::string& text) -> std::string {
        double value = 0.0;
        if (!CLI::detail::lexical_cast(text, value)) return "'" + text + "' is not a number";
        const bool ok = strict ? value > 0.0 : value >= 0.0;  // false for NaN
        return ok ? std::string() : "must be " + bound + " (got " + text + ")";
      },
      name);
}
}  // namespace detail

/// Accepts numbers >= 0 ("must be >= 0 (got -1)").
inline const CLI::Validator kNonNegative = detail::lower_bound_check(false, "NONNEGATIVE");
/// Accepts numbers > 0 ("must be > 0 (got 0)").
inline const CLI::Validator kPositive = detail::lower_bound_check(true, "POSITIVE");

}  // namespace inspect3d::cli
