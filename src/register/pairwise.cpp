#include "inspect3d/register/pairwise.hpp"

#include <algorithm>
#include <chrono>
#include <optional>
#include <string>

#include "inspect3d/cloud/transform.hpp"
#include "inspect3d/core/error.hpp"
#include "inspect3d/core/format.hpp"
#include "pairwise_internal.hpp"

namespace inspect3d::reg {
namespace {

using Clock = std::chrono::steady_clock;

double ms_since(Clock::time_point t0) {
  return std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
}

double bbox_diagonal(const PointCloud& c) {
  Eigen::AlignedBox3f box;
  for (size_t i = 0; i < c.size(); ++i)
    if (c.is_valid(i) && c.positions[i].allFinite()) box.extend(c.positions[i]);
  return box.isEmpty() ? 0.0 : static_cast<double>(box.diagonal().norm());
}

// The texture pairs the coarse pose rests on, kept to check the fine pose against them.
struct TexturePairs {
  std::vector<Eigen::Vector3d> source, target;
};

RegistrationResult texture_coarse(const View& source, const View& target, const PairwiseParams& p,
                                  TexturePairs& pairs) {
  const ViewFeatures fs = extract_features(source.cloud, p.features);
  const ViewFeatures ft = extract_features(target.cloud, p.features);
  TextureCoarseParams tp = p.texture;
  if (tp.method == TexturePoseMethod::Epnp && !target.camera)
    tp.method = TexturePoseMethod::Kabsch3d;
  const PosedDevice cam = target.camera ? *target.camera : PosedDevice{};
  TextureCoarseResult r = coarse_from_texture(fs, ft, cam, tp);
  for (const auto& m : r.inliers) {
    pairs.source.push_back(fs.p_in_cloud[static_cast<size_t>(m.source)]);
    pairs.target.push_back(ft.p_in_cloud[static_cast<size_t>(m.target)]);
  }
  return r.registration;
}

// Chi-square of the fine pose against the texture pairs' own pose estimate: the pairs give the
// pose with a covariance (Gauss-Newton about their centroid, sigma from their residuals); a fine
// pose far outside it means geometry and texture disagree, as when ICP slides along a nearly
// symmetric part (a turned end cover) or settles on a symmetric twin. 6 degrees of freedom.
double texture_disagreement(const TexturePairs& pairs, const Eigen::Isometry3d& coarse,
                            const Eigen::Isometry3d& fine) {
  const size_t n = pairs.source.size();
  if (n < 8) return 0.0;
  Eigen::Vector3d c = Eigen::Vector3d::Zero();
  for (const auto& t : pairs.target) c += t;
  c /= static_cast<double>(n);
  Eigen::Matrix<double, 6, 6> H = Eigen::Matrix<double, 6, 6>::Zero();
  double sum_sq = 0.0;
  for (size_t i = 0; i < n; ++i) {
    const Eigen::Vector3d y = coarse * pairs.source[i];
    sum_sq += (y - pairs.target[i]).squaredNorm();
    Eigen::Matrix<double, 3, 6> J;
    const Eigen::Vector3d a = y - c;
    J.leftCols<3>() << 0, a.z(), -a.y(), -a.z(), 0, a.x(), a.y(), -a.x(), 0;  // -[a]x
    J.rightCols<3>().setIdentity();
    H += J.transpose() * J;
  }
  const double sigma_sq = std::max(sum_sq / static_cast<double>(3 * n - 6), 1e-12);
  const Eigen::Isometry3d D = fine * coarse.inverse();
  Eigen::Matrix<double, 6, 1> d;
  const Eigen::AngleAxisd aa(D.linear());
  d.head<3>() = aa.angle() * aa.axis();
  d.tail<3>() = D * c - c;
  return d.dot(H * d) / sigma_sq;
}

// What the axis coarse stage did: whether its pose was used, and the target view's own axis when
// it fitted one (so that the check after ICP does not fit it again).
struct AxisStage {
  bool used = false;
  bool target_fitted = false;
  std::optional<SymmetryAxis> target_axis;
};

// The target's axis for the axis coarse stage: given, or estimated from the target itself.
std::optional<SymmetryAxis> target_axis_for_coarse(const View& target, const PairwiseParams& p,
                                                   AxisStage& stage) {
  const SymmetryGroup& sym = p.geometry.target_symmetry;
  if (sym.near_revolution_axis) return sym.near_revolution_axis;
  if (sym.continuous_axis) return sym.continuous_axis;
  if (!sym.empty() || !p.estimate_target_axis) return std::nullopt;
  stage.target_fitted = true;
  stage.target_axis = fit_revolution_axis(target.cloud, p.target_axis).axis;
  return stage.target_axis;
}

// Where FPFH found nothing: the pose from the two revolution axes and profiles, when both have
// one (PairwiseParams::axis_coarse). `fpfh` is returned unchanged otherwise.
RegistrationResult axis_coarse(const View& source, const View& target, const PairwiseParams& p,
                               RegistrationResult fpfh, std::optional<Eigen::Isometry3d>& twin,
                               AxisStage& stage) {
  const std::optional<SymmetryAxis> target_axis = target_axis_for_coarse(target, p, stage);
  if (!target_axis) return fpfh;
  const std::optional<SymmetryAxis> source_axis =
      fit_revolution_axis(source.cloud, p.target_axis).axis;
  if (!source_axis) return fpfh;
  AxisCoarseResult a =
      coarse_from_axes(source.cloud, *source_axis, target.cloud, *target_axis, p.axis);
  if (a.registration.status != RegistrationStatus::Ok) {
    fpfh.reason += "; " + a.registration.reason;
    return fpfh;
  }
  stage.used = true;
  twin = a.runner_up;
  a.registration.reason = "FPFH: " + fpfh.reason + "; pose from the revolution axes instead";
  return a.registration;
}

RegistrationResult geometry_coarse(View& source, View& target, const PairwiseParams& p,
                                   std::optional<Eigen::Isometry3d>& twin, AxisStage& axes) {
  ensure_normals(source, p.normals);
  ensure_normals(target, p.normals);
  GeometryCoarseParams gp = p.geometry;
  if (!(gp.voxel_mm > 0.0f)) {
    const double d = bbox_diagonal(source.cloud);
    if (!(d > 0.0)) throw InputError(source.name + ": the cloud has no extent for the FPFH voxel");
    gp.voxel_mm = static_cast<float>(d * p.geometry_voxel_fraction);
  }
  const GeometryCoarseResult r = coarse_from_geometry(source.cloud, target.cloud, gp);
  // A runner-up far from the best with at least half its score may be a symmetric twin that
  // the down-sampled score could not tell apart; ICP decides (check_agreement).
  if (r.second_score >= 0.5 * r.best_score && r.second_score > 0)
    twin = r.second_target_from_source;
  if (r.registration.status == RegistrationStatus::Failed && p.axis_coarse && p.fine &&
      p.near_axis_starts > 1)
    return axis_coarse(source, target, p, r.registration, twin, axes);
  return r.registration;
}

// The coarse pose came from the shape alone (FPFH, or the revolution axes).
bool geometric(const PairwiseResult& r) {
  return r.coarse_method == "geometry" || r.coarse_method == "axes";
}

// A pose turned about the near-symmetry axis that the evidence does not rule out, described. On a
// CAD reference every source point has surface to land on, so a lower surface score refutes a
// pose. A view-to-view target covers only what its camera saw: a pose that turns the source's
// features out of that coverage loses nothing by it, and may even score higher than the right
// pose. There a rival is refuted only by geometry that contradicts it (conflict) as well.
std::optional<std::string> near_axis_rival(const detail::NearAxisOutcome& o, bool partial_target,
                                           const PairwiseParams& p) {
  const double gap = std::max(p.near_axis_min_score_gap, 3.0 * o.best_misfit);
  for (const detail::NearAxisFit& other : o.others) {
    const bool by_surface = other.on <= o.best_score - gap;
    const bool by_conflict = other.conflict >= o.best_conflict + p.near_axis_min_score_gap;
    if (by_surface && (!partial_target || by_conflict)) continue;
    return "a pose turned about the part's near-symmetry axis fits as well after ICP (" +
           std::to_string(other.on) + " vs " + std::to_string(o.best_score) +
           " of the points on the surface, " + std::to_string(other.conflict) + " vs " +
           std::to_string(o.best_conflict) + " contradicting it, " +
           std::to_string(o.others.size() + 1) + " refined poses)";
  }
  return std::nullopt;
}

// The fine result must agree with the evidence of the coarse stage: an ambiguous coarse pose
// stays ambiguous; texture pairs that contradict the fine pose make it ambiguous; and a symmetric
// twin of the geometry stage that ICP refines to an equally good fit makes it ambiguous too.
void check_agreement(PairwiseResult& out, const TexturePairs& pairs,
                     const std::optional<Eigen::Isometry3d>& twin, const View& source,
                     const IcpTarget& target, const PairwiseParams& p) {
  auto mark = [&](const std::string& why) {
    out.result.status = RegistrationStatus::Ambiguous;
    out.result.reason = why;
  };
  // On a target that is a solid of revolution but for small features, the down-sampled coarse
  // score cannot tell poses turned about its axis apart, but full-resolution ICP fits can.
  const bool near_axis =
      geometric(out) && p.near_axis_starts > 1 && p.geometry.target_symmetry.near_revolution_axis;
  if (!out.result.trustworthy() && !near_axis) return;  // ICP's own verdict stands
  if (out.coarse.status == RegistrationStatus::Ambiguous && !near_axis)
    return mark("coarse pose ambiguous (symmetric part?): " + out.coarse.reason);
  const std::optional<double> chi2 = texture_contradiction(
      pairs.source, pairs.target, out.coarse.target_from_source, out.result.target_from_source,
      out.result.target_from_source * cloud::centroid(source.cloud), p);
  if (chi2)
    return mark("the fine pose disagrees with the texture pairs (chi-square " +
                std::to_string(*chi2) + " > " + std::to_string(p.texture_agreement_chi2) +
                ", 6 dof): geometry alone may slide on this part");
  if (near_axis) {
    const detail::NearAxisOutcome o =
        detail::best_about_near_axis(source.cloud, target, out.result, twin, p);
    out.result = o.best;
    if (!out.result.trustworthy()) return;  // no start gave a trustworthy fit
    if (const std::optional<std::string> why =
            near_axis_rival(o, out.estimated_target_axis.has_value(), p))
      mark(*why);
    return;
  }
  if (!twin) return;
  const RegistrationResult other = icp(source.cloud, target, *twin, p.icp);
  if (!other.trustworthy() || other.fitness < p.twin_fitness_ratio * out.result.fitness ||
      rotation_difference_rad(other.target_from_source, out.result.target_from_source) <= 0.01)
    return;
  // ICP may carry the runner-up onto a twin of the best under the target's own symmetry: the
  // same answer. Both poses are fine poses here, good to ~0.01 deg / 10 um.
  const SymmetryGroup& sym = p.geometry.target_symmetry;
  if (!sym.empty() && sym.equivalent(out.result.target_from_source, other.target_from_source,
                                     cloud::centroid(source.cloud), 0.01, 0.05))
    return;
  mark("a second pose fits as well after ICP (fitness " + std::to_string(other.fitness) + " vs " +
       std::to_string(out.result.fitness) + "): symmetric part?");
}

// A target of unknown symmetry may still be a turned part: its own near-revolution axis, when
// its normals show one, gets the same multi-start check as a CAD reference's (check_agreement).
std::optional<SymmetryAxis> estimated_target_axis(const PairwiseResult& out, const View& target,
                                                  const PairwiseParams& p) {
  const SymmetryGroup& given = p.geometry.target_symmetry;
  if (!geometric(out) || !p.estimate_target_axis || p.near_axis_starts <= 1 || !given.empty() ||
      given.near_revolution_axis || !target.cloud.has_normals())
    return std::nullopt;
  return fit_revolution_axis(target.cloud, p.target_axis).axis;
}

// The texture's own pixels fix what the surface and the keypoint anchors leave loose: the turn of
// a nearly symmetric part (photometric.hpp). Only where the texture stage found the print, and
// only a trusted ICP pose is refined (the step has a basin of a few pixels).
void refine_on_texture(PairwiseResult& out, const View& source, const View& target,
                       const PairwiseParams& p) {
  PhotometricResult& ph = out.photometric;
  if (!p.photometric.enabled) {
    ph.reason = "disabled";
    return;
  }
  if (out.coarse_method != "texture") {
    ph.reason = "not run: the coarse pose did not come from the texture";
    return;
  }
  if (!out.result.trustworthy()) {
    ph.reason = "not run: the ICP pose is not trusted";
    return;
  }
  out.photometric = refine_photometric(source, target, out.result.target_from_source, p.photometric,
                                       out.result.information_centre);
  if (!out.photometric.applied) return;
  out.result.target_from_source = out.photometric.target_from_source;
  out.result.information = out.photometric.information;
}

// PairwiseParams::min_condition_ratio_untextured: a nearly free direction that only the texture
// could have held, and did not.
void check_surface_conditioning(PairwiseResult& out, const PairwiseParams& p) {
  if (out.coarse_method == "init" || !out.result.trustworthy() || out.photometric.applied) return;
  if (!(out.result.condition_ratio < p.min_condition_ratio_untextured)) return;
  out.result.status = RegistrationStatus::IllConditioned;
  out.result.reason = "the surface leaves one direction nearly free (condition ratio " +
                      format_number(out.result.condition_ratio, 4) + " < " +
                      format_number(p.min_condition_ratio_untextured, 4) +
                      ") and no printed texture held it: a turned part may be spun about its axis";
}

}  // namespace

std::optional<double> texture_contradiction(const std::vector<Eigen::Vector3d>& source,
                                            const std::vector<Eigen::Vector3d>& target,
                                            const Eigen::Isometry3d& coarse,
                                            const Eigen::Isometry3d& fine,
                                            const Eigen::Vector3d& centre,
                                            const PairwiseParams& p) {
  if (source.size() != target.size())
    throw InputError("texture_contradiction: source and target pair counts differ");
  const double chi2 = texture_disagreement(TexturePairs{source, target}, coarse, fine);
  // Texture poses carry systematic errors beyond their formal covariance (keypoint bias,
  // lifting), ~0.03-0.07 deg here: a disagreement must also exceed an absolute floor.
  const Eigen::Isometry3d D = coarse * fine.inverse();
  const bool far = Eigen::AngleAxisd(D.linear()).angle() > p.texture_agreement_min_rad ||
                   (D * centre - centre).norm() > p.texture_agreement_min_mm;
  if (chi2 > p.texture_agreement_chi2 && far) return chi2;
  return std::nullopt;
}

const char* to_string(CoarseMethod m) {
  switch (m) {
    case CoarseMethod::Auto:
      return "auto";
    case CoarseMethod::Texture:
      return "texture";
    case CoarseMethod::Geometry:
      return "geometry";
    case CoarseMethod::None:
      return "none";
  }
  return "unknown";
}

CoarseMethod coarse_method_from_string(const std::string& s, const std::string& where) {
  for (CoarseMethod m :
       {CoarseMethod::Auto, CoarseMethod::Texture, CoarseMethod::Geometry, CoarseMethod::None})
    if (s == to_string(m)) return m;
  throw InputError(where + ": unknown coarse method '" + s +
                   "' (expected auto, texture, geometry or none)");
}

PairwiseResult register_views(View& source, View& target, const PairwiseParams& p,
                              const std::optional<Eigen::Isometry3d>& init,
                              const IcpTarget* prepared_target) {
  PairwiseResult out;
  TexturePairs pairs;
  std::optional<Eigen::Isometry3d> twin;  // geometry: the best hypothesis far from the best
  AxisStage axes;  // geometry: whether the coarse pose came from the axes (its turn arbitrary)
  auto t0 = Clock::now();
  if (init || p.coarse == CoarseMethod::None) {
    out.coarse.target_from_source = init.value_or(Eigen::Isometry3d::Identity());
    out.coarse.status = RegistrationStatus::Ok;
    out.coarse_method = "init";
  } else {
    const bool textured = source.has_texture() && target.has_texture();
    if (p.coarse == CoarseMethod::Texture && !textured)
      throw InputError(
          "coarse method 'texture' needs two organized views with a 'texture' field (" +
          source.name + ", " + target.name + ")");
    if (p.coarse == CoarseMethod::Texture || (p.coarse == CoarseMethod::Auto && textured)) {
      out.coarse = texture_coarse(source, target, p, pairs);
      out.coarse_method = "texture";
    }
    if (p.coarse == CoarseMethod::Geometry ||
        (p.coarse == CoarseMethod::Auto && out.coarse.status != RegistrationStatus::Ok)) {
      pairs = {};
      out.coarse = geometry_coarse(source, target, p, twin, axes);
      out.coarse_method = axes.used ? "axes" : "geometry";
    }
  }
  out.coarse_ms = ms_since(t0);
  t0 = Clock::now();
  if (out.coarse.status == RegistrationStatus::Failed || !p.fine) {
    out.result = out.coarse;
    out.fine_ms = 0.0;
    return out;
  }
  const IcpTarget prepared =
      prepared_target ? *prepared_target : IcpTarget(target.cloud, p.icp.normal_neighbours);
  IcpAnchors anchors;  // texture pairs hold what the surface leaves free (icp.hpp)
  if (p.texture_anchors) anchors = {pairs.source, pairs.target, 1.0};
  out.result = icp(source.cloud, prepared, out.coarse.target_from_source, p.icp, anchors);
  // From the axes the first ICP ran from an arbitrary turn: the near-axis starts try the others,
  // unless the view cannot fix the turn at all (a bare rim: ill-conditioned from every start).
  if (out.result.trustworthy() ||
      (axes.used && out.result.status != RegistrationStatus::IllConditioned)) {
    out.estimated_target_axis =
        axes.target_fitted ? axes.target_axis : estimated_target_axis(out, target, p);
    if (out.estimated_target_axis) {
      PairwiseParams checked = p;
      checked.geometry.target_symmetry.near_revolution_axis = out.estimated_target_axis;
      check_agreement(out, pairs, twin, source, prepared, checked);
    } else {
      check_agreement(out, pairs, twin, source, prepared, p);
    }
  }
  // Last, on a pose the checks above trusted: the texture pairs' own check must judge ICP's pose,
  // since the photometric step sides with the texture where the two disagree.
  refine_on_texture(out, source, target, p);
  check_surface_conditioning(out, p);
  out.fine_ms = ms_since(t0);
  return out;
}

}  // namespace inspect3d::reg
