#pragma once
// Robust kernels for iteratively reweighted least squares (IRLS). Each returns the weight
// w(e) = rho'(e) / e of a residual e (mm) for a kernel of scale k (mm), so that minimizing
// sum w_i e_i^2 with weights frozen per iteration minimizes sum rho(e_i) (Zhang 1997,
// "Parameter estimation techniques", Sec. 5, Table 1; Babin et al. 2019, "Analysis of robust
// functions for registration algorithms", Table I).
#include <cmath>

namespace inspect3d::reg {

enum class RobustKernel {
  None,    ///< plain least squares: w = 1
  Huber,   ///< quadratic inside k, linear outside: w = min(1, k/|e|)
  Tukey,   ///< biweight, rejects |e| > k entirely: w = (1 - (e/k)^2)^2 inside, 0 outside
  Cauchy,  ///< heavy-tailed, never zero: w = 1 / (1 + (e/k)^2)
};

[[nodiscard]] const char* to_string(RobustKernel k);

/// IRLS weight of residual `e` (mm) for kernel `kernel` with scale `k_mm` (> 0).
[[nodiscard]] inline double robust_weight(RobustKernel kernel, double e, double k_mm) {
  const double a = std::abs(e);
  switch (kernel) {
    case RobustKernel::None:
      return 1.0;
    case RobustKernel::Huber:
      return a <= k_mm ? 1.0 : k_mm / a;
    case RobustKernel::Tukey: {
      if (a >= k_mm) return 0.0;
      const double u = 1.0 - (a / k_mm) * (a / k_mm);
      return u * u;
    }
    case RobustKernel::Cauchy:
      return 1.0 / (1.0 + (a / k_mm) * (a / k_mm));
  }
  return 1.0;
}

}  // namespace inspect3d::reg
