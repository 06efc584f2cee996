#include "inspect3d/thermo/tsr.hpp"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>

#include "inspect3d/core/error.hpp"

namespace inspect3d::thermo {
namespace {

int first_fitted_frame(const Thermogram& t, const TsrParams& p) {
  if (p.first_frame >= 0) return p.first_frame;
  const Excitation& e = t.excitation;
  const double lit_until = e.start_s + (e.kind == ExcitationKind::Flash ? e.duration_s : 0.0);
  int k = 0;
  while (k < t.frames() && (t.times_s[k] - e.start_s <= 0.0 || t.times_s[k] < lit_until - 1e-9))
    ++k;
  return k;
}

/// Mean of the frames before the excitation per pixel; frame 0 when there are none and frame 0
/// is at the start (a step: no rise yet). A flash seen only after it has no baseline.
std::vector<double> baselines(const Thermogram& t) {
  int pre = 0;
  while (pre < t.frames() && t.times_s[pre] < t.excitation.start_s - 1e-9) ++pre;
  if (pre == 0 && t.times_s[0] > t.excitation.start_s + 1e-9)
    throw input_error(t.source, "tsr baseline",
                      "no frame before or at the excitation start (" +
                          std::to_string(t.excitation.start_s) +
                          " s) to take the temperature rise from");
  const int count = std::max(pre, 1);
  std::vector<double> b(t.frame_pixels(), 0.0);
  for (int k = 0; k < count; ++k)
    for (size_t p = 0; p < b.size(); ++p) b[p] += t.frame(k)[p];
  for (double& v : b) v /= count;
  return b;
}

/// The least-squares solver of the fit, the same for every pixel: coefficients = P * ln dT.
Eigen::MatrixXd fit_operator(const std::vector<double>& u, int degree) {
  Eigen::MatrixXd a(static_cast<int>(u.size()), degree + 1);
  for (int i = 0; i < a.rows(); ++i)
    for (int j = 0; j <= degree; ++j) a(i, j) = std::pow(u[i], j);
  return a.colPivHouseholderQr().solve(Eigen::MatrixXd::Identity(a.rows(), a.rows()));
}

/// sum_j a_j * d^order/du^order (u^j), divided by s^order.
double evaluate(const float* a, int degree, double u, int order, double scale) {
  double sum = 0.0;
  for (int j = order; j <= degree; ++j) {
    double factor = 1.0;
    for (int m = 0; m < order; ++m) factor *= j - m;
    sum += a[j] * factor * std::pow(u, j - order);
  }
  return sum / std::pow(scale, order);
}

ImageF evaluate_image(const TsrResult& r, double t_s, int order) {
  ImageF img(r.width, r.height);
  const double u = (std::log(t_s) - r.log_time_centre) / r.log_time_scale;
  for (size_t p = 0; p < img.pixels.size(); ++p) {
    const double v =
        evaluate(r.coefficients.data() + p * (r.degree + 1), r.degree, u, order, r.log_time_scale);
    img.pixels[p] = static_cast<float>(order == 0 ? std::exp(v) : v);
  }
  return img;
}

}  // namespace

ImageF TsrResult::reconstructed(double t_s) const { return evaluate_image(*this, t_s, 0); }
ImageF TsrResult::first_derivative(double t_s) const { return evaluate_image(*this, t_s, 1); }
ImageF TsrResult::second_derivative(double t_s) const { return evaluate_image(*this, t_s, 2); }

TsrResult run_tsr(const Thermogram& t, const TsrParams& params) {
  if (params.degree < 1 || params.degree > 9)
    throw input_error(t.source, "tsr.degree", std::to_string(params.degree) + " (need 1..9)");
  TsrResult r;
  r.width = t.width;
  r.height = t.height;
  r.degree = params.degree;
  r.first_frame = first_fitted_frame(t, params);
  const int m = t.frames() - r.first_frame;
  if (m < params.degree + 2)
    throw input_error(t.source, "tsr.first_frame",
                      std::to_string(m) + " frames after the excitation, need degree + 2 = " +
                          std::to_string(params.degree + 2));
  std::vector<double> log_t;
  for (int k = r.first_frame; k < t.frames(); ++k) {
    r.times_s.push_back(t.times_s[k] - t.excitation.start_s);
    log_t.push_back(std::log(r.times_s.back()));
  }
  r.log_time_centre = 0.5 * (log_t.front() + log_t.back());
  r.log_time_scale = std::max(1e-9, 0.5 * (log_t.back() - log_t.front()));
  std::vector<double> u;
  for (double l : log_t) u.push_back((l - r.log_time_centre) / r.log_time_scale);
  const Eigen::MatrixXd op = fit_operator(u, params.degree);
  r.baseline = baselines(t);
  r.coefficients.assign(t.frame_pixels() * (params.degree + 1), 0.0f);
  std::vector<int> clamped(t.frame_pixels(), 0);
  tbb::task_arena arena(params.threads > 0 ? params.threads : tbb::task_arena::automatic);
  arena.execute([&] {
    tbb::parallel_for(tbb::blocked_range<size_t>(0, t.frame_pixels(), 256), [&](const auto& rg) {
      Eigen::VectorXd y(m);
      for (size_t p = rg.begin(); p != rg.end(); ++p) {
        for (int i = 0; i < m; ++i) {
          const double rise = t.frame(r.first_frame + i)[p] - r.baseline[p];
          if (rise <= 1e-6) ++clamped[p];
          y(i) = std::log(std::max(rise, 1e-6));  // 1 uK: below any camera's noise
        }
        const Eigen::VectorXd a = op * y;
        for (int j = 0; j <= params.degree; ++j)
          r.coefficients[p * (params.degree + 1) + j] = static_cast<float>(a(j));
      }
    });
  });
  for (int c : clamped) r.clamped_samples += c;
  return r;
}

}  // namespace inspect3d::thermo
