#include "inspect3d/sim/view.hpp"

#include <algorithm>
#include <cmath>

#include "inspect3d/core/error.hpp"
#include "seeding.hpp"

namespace inspect3d::sim {
namespace {

// Standard normal from two hashed uniforms (Box-Muller), seeded per pixel: no thread dependence.
double gaussian(std::uint64_t seed, std::uint64_t pixel) {
  const double u1 = detail::unit_from_bits(detail::mix_seed(seed, {pixel, 0x51}));
  const double u2 = detail::unit_from_bits(detail::mix_seed(seed, {pixel, 0x52}));
  return std::sqrt(-2.0 * std::log(std::max(u1, 1e-300))) * std::cos(2.0 * 3.14159265358979 * u2);
}

double median_lit_dn(const ImageU16& dn, const ImageU8& mask, double min_dn) {
  std::vector<std::uint16_t> lit;
  for (size_t i = 0; i < dn.size(); ++i)
    if (mask.pixels[i] && dn.pixels[i] >= min_dn) lit.push_back(dn.pixels[i]);
  if (lit.empty()) return 1.0;
  auto mid = lit.begin() + static_cast<std::ptrdiff_t>(lit.size() / 2);
  std::nth_element(lit.begin(), mid, lit.end());
  return std::max<double>(1.0, *mid);
}

}  // namespace

PointCloud render_view(const Scene& scene, const Rig& rig, const ViewParams& p) {
  if (p.camera < 0 || p.camera >= static_cast<int>(rig.cameras.size()))
    throw input_error("view", "camera", "index " + std::to_string(p.camera) + " out of range");
  if (!(p.depth_sigma_mm > 0.0) || !std::isfinite(p.depth_sigma_mm))
    throw input_error("view", "depth_sigma_mm", "must be finite and > 0");
  Rig one = rig;
  one.cameras = {rig.cameras[static_cast<size_t>(p.camera)]};
  const CaptureRenderer renderer(scene, one, p.render);
  RenderResult result = renderer.start_result();
  FrameSpec white;  // Constant, level 1
  white.role = "white";
  renderer.render_frame(0, white, result);
  const CameraRender& cam = result.cameras[0];
  const ImageU16& dn = cam.frames.back();
  const GroundTruthImages& gt = cam.ground_truth;
  const double ref_dn = median_lit_dn(dn, gt.mask, p.min_dn);
  const Eigen::Vector3d centre = one.cameras[0].device.dev_from_world.inverse().translation();

  PointCloud cloud;
  cloud.resize_organized(gt.width, gt.height);
  // Both fields exist before either is referenced: add_scalar may reallocate the field list.
  cloud.add_scalar("texture", 0.0f);
  cloud.add_scalar("uncertainty", NAN);
  auto& texture = cloud.scalar("texture")->values;
  auto& sigma = cloud.scalar("uncertainty")->values;
  const std::uint64_t noise_seed = detail::mix_seed(p.render.seed, {0x7669657700ull});
  for (size_t i = 0; i < cloud.size(); ++i) {
    texture[i] = dn.pixels[i];
    const Eigen::Vector3d x(gt.xyz[3 * i], gt.xyz[3 * i + 1], gt.xyz[3 * i + 2]);
    if (!gt.mask.pixels[i] || dn.pixels[i] < p.min_dn || !x.allFinite()) continue;
    const double s = p.depth_sigma_mm * std::clamp(std::sqrt(ref_dn / dn.pixels[i]), 0.5, 4.0);
    const Eigen::Vector3d ray = (x - centre).normalized();
    const Eigen::Vector3d noisy =
        p.render.noise ? (x + s * gaussian(noise_seed, i) * ray).eval() : x;
    cloud.positions[i] = noisy.cast<float>();
    cloud.valid[i] = 1;
    sigma[i] = static_cast<float>(s);
  }
  return cloud;
}

Rig binned_rig(const Rig& rig, int factor) {
  if (factor < 1) throw input_error("rig", "binning", "must be >= 1");
  Rig out = rig;
  for (auto& c : out.cameras) {
    PinholeModel& m = c.device.model;
    m.width /= factor;
    m.height /= factor;
    // Binned pixel j covers original pixels factor*j .. factor*j + factor - 1, so its centre is at
    // original coordinate factor*j + (factor - 1) / 2:  x_new = (x_old - (factor - 1) / 2) /
    // factor.
    const double off = 0.5 * (factor - 1);
    m.K(0, 0) /= factor;
    m.K(1, 1) /= factor;
    m.K(0, 1) /= factor;
    m.K(0, 2) = (m.K(0, 2) - off) / factor;
    m.K(1, 2) = (m.K(1, 2) - off) / factor;
    c.lens.pixel_pitch_mm *= factor;
  }
  return out;
}

}  // namespace inspect3d::sim
