#include "inspect3d/thermo/pct.hpp"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>

#include "inspect3d/core/error.hpp"
#include "inspect3d/thermo/ppt.hpp"

namespace inspect3d::thermo {
namespace {

/// A (frames x pixels), each column (a pixel's history) standardised.
Eigen::MatrixXf standardised(const Thermogram& t, int first) {
  const int m = t.frames() - first;
  const auto np = static_cast<Eigen::Index>(t.frame_pixels());
  Eigen::MatrixXf a(m, np);
  for (int k = 0; k < m; ++k)
    for (Eigen::Index p = 0; p < np; ++p) a(k, p) = t.frame(first + k)[p];
  for (Eigen::Index p = 0; p < np; ++p) {
    auto col = a.col(p);
    const float mean = col.mean();
    col.array() -= mean;
    const float sd = std::sqrt(col.squaredNorm() / m);
    if (sd > 0.0f)
      col /= sd;
    else
      col.setZero();
  }
  return a;
}

}  // namespace

PctResult run_pct(const Thermogram& t, const PctParams& params) {
  PptParams window;
  window.first_frame = params.first_frame;
  const FrameWindow w = ppt_window(t, window);
  const int m = w.count;
  if (params.components < 1 || params.components > m)
    throw input_error(t.source, "pct.components",
                      std::to_string(params.components) + " (need 1.." + std::to_string(m) + ")");
  const Eigen::MatrixXf a = standardised(t, w.first);
  const Eigen::MatrixXd gram = (a * a.transpose()).cast<double>();
  const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eig(gram);
  const double total = std::max(1e-30, eig.eigenvalues().sum());
  PctResult r;
  r.width = t.width;
  r.height = t.height;
  r.first_frame = w.first;
  for (int c = 0; c < params.components; ++c) {
    const int i = m - 1 - c;  // eigenvalues ascend
    Eigen::VectorXd u = eig.eigenvectors().col(i);
    Eigen::Index big = 0;
    u.cwiseAbs().maxCoeff(&big);
    if (u(big) < 0) u = -u;
    const double lambda = std::max(0.0, eig.eigenvalues()(i));
    const Eigen::VectorXf v = a.transpose() * u.cast<float>();  // = s * (row of V^T)
    ImageF img(t.width, t.height);
    const float inv_s = lambda > 0.0 ? static_cast<float>(1.0 / std::sqrt(lambda)) : 0.0f;
    for (Eigen::Index p = 0; p < v.size(); ++p) img.pixels[p] = v(p) * inv_s;
    r.eofs.push_back(std::move(img));
    r.profiles.emplace_back(u.data(), u.data() + u.size());
    r.explained.push_back(lambda / total);
  }
  return r;
}

}  // namespace inspect3d::thermo
