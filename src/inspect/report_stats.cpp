// Statistics and histogram of the combined deviation cloud (summary.json "deviation_mm" and the
// report's histogram).
#include <algorithm>
#include <cmath>
#include <limits>

#include "inspect3d/inspect/report.hpp"

namespace inspect3d::inspect {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

/// Quantile q of sorted values, type 7 of Hyndman & Fan (1996): h = (n - 1) q, linear between
/// the order statistics around h.
double quantile_sorted(const std::vector<double>& sorted, double q) {
  const double h = (double(sorted.size()) - 1.0) * q;
  const size_t lo = static_cast<size_t>(std::floor(h));
  const size_t hi = std::min(lo + 1, sorted.size() - 1);
  return sorted[lo] + (h - double(lo)) * (sorted[hi] - sorted[lo]);
}

struct Gathered {
  std::vector<double> values;
  double sigma_sum = 0.0;
  size_t sigma_count = 0, within = 0;
};

Gathered gather(const PointCloud& cloud, const InspectParams& params) {
  Gathered g;
  const ScalarField* dev = cloud.scalar("deviation");
  const ScalarField* sig = cloud.scalar("deviation_sigma");
  if (dev == nullptr) return g;
  g.values.reserve(cloud.size());
  for (size_t i = 0; i < cloud.size(); ++i) {
    const double d = dev->values[i];
    if (!cloud.is_valid(i) || !std::isfinite(d)) continue;
    g.values.push_back(d);
    const ToleranceBand& band = band_at(params, cloud.origin + cloud.positions[i].cast<double>());
    if (d >= band.lower_mm && d <= band.upper_mm) ++g.within;
    if (sig != nullptr && std::isfinite(sig->values[i])) {
      g.sigma_sum += sig->values[i];
      ++g.sigma_count;
    }
  }
  return g;
}

}  // namespace

DeviationStatistics deviation_statistics(const PointCloud& combined, const InspectParams& params) {
  DeviationStatistics s;
  s.points = combined.size();
  Gathered g = gather(combined, params);
  s.count = g.values.size();
  s.mean_sigma = g.sigma_count > 0 ? g.sigma_sum / double(g.sigma_count) : kNaN;
  if (s.count == 0) {
    s.mean = s.std = s.rms = s.min = s.max = s.q05 = s.q50 = s.q95 = s.fraction_within = kNaN;
    return s;
  }
  double sum = 0.0, sum_sq = 0.0;
  for (double d : g.values) {
    sum += d;
    sum_sq += d * d;
  }
  const double n = double(s.count);
  s.mean = sum / n;
  s.rms = std::sqrt(sum_sq / n);
  double centred_sq = 0.0;  // second pass: no cancellation when |mean| >> std
  for (double d : g.values) centred_sq += (d - s.mean) * (d - s.mean);
  s.std = std::sqrt(centred_sq / n);
  std::sort(g.values.begin(), g.values.end());
  s.min = g.values.front();
  s.max = g.values.back();
  s.q05 = quantile_sorted(g.values, 0.05);
  s.q50 = quantile_sorted(g.values, 0.50);
  s.q95 = quantile_sorted(g.values, 0.95);
  s.fraction_within = double(g.within) / n;
  return s;
}

DeviationHistogram deviation_histogram(const PointCloud& combined, double range_mm, int bins) {
  DeviationHistogram h;
  h.range_mm = range_mm;
  h.counts.assign(static_cast<size_t>(std::max(bins, 1)), 0);
  const ScalarField* dev = combined.scalar("deviation");
  if (dev == nullptr || !(range_mm > 0)) return h;
  const double width = 2.0 * range_mm / double(h.counts.size());
  for (size_t i = 0; i < combined.size(); ++i) {
    const double d = dev->values[i];
    if (!combined.is_valid(i) || !std::isfinite(d)) continue;
    if (d < -range_mm) {
      ++h.below;
    } else if (d > range_mm) {
      ++h.above;
    } else {
      const auto b = static_cast<size_t>(std::floor((d + range_mm) / width));
      ++h.counts[std::min(b, h.counts.size() - 1)];  // d == +range goes in the last bin
    }
  }
  return h;
}

}  // namespace inspect3d::inspect
