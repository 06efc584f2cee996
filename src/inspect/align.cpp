// Alignment of one view to the reference (Qian2021, Sec. 2.4, steps 1-4).
#include <tbb/parallel_invoke.h>

#include <algorithm>
#include <chrono>

#include "inspect3d/cloud/transform.hpp"
#include "inspect3d/core/error.hpp"
#include "inspect3d/register/kabsch.hpp"
#include "pipeline_internal.hpp"

namespace inspect3d::inspect::detail {

namespace {

struct LibraryCoarse {
  reg::RegistrationResult reference_from_view;  ///< coarse pose in the reference frame
  std::vector<Eigen::Vector3d> view_points, reference_points;  ///< inlier pairs (agreement)
  int keyframe_id = -1, matches = 0;
};

// The view's features for steps 1 and 2: ORB for the retrieval, SIFT for the pairs, both from
// one texture image. The two extractions (and the retrieval, which needs only ORB) do not depend
// on each other and run side by side: on 2 cores the view no longer waits for one, then the other
// (inspect_view_bench). Each result is what the serial order gave: nothing is shared but reads.
struct ViewTextureFeatures {
  std::vector<reg::RetrievalCandidate> ranked;  ///< step 1: keyframes by ORB matches
  reg::ViewFeatures sift;                       ///< step 2, at p.view_sift.detect_scale
};

ViewTextureFeatures view_texture_features(const reg::View& view, const reg::StandardLibrary& lib,
                                          const InspectParams& p) {
  const reg::FeatureParams orb_params = reg::LibraryParams::orb_defaults();
  const ImageU8 image = reg::texture_image(view.cloud, p.view_sift.texture_field);
  ViewTextureFeatures out;
  tbb::parallel_invoke(
      [&] {
        const bool same = orb_params.texture_field == p.view_sift.texture_field;
        const reg::ViewFeatures orb = reg::extract_features(
            same ? image : reg::texture_image(view.cloud, orb_params.texture_field), view.cloud,
            orb_params);
        out.ranked = reg::retrieve(lib, orb, p.retrieval);
      },
      [&] { out.sift = reg::extract_features(image, view.cloud, p.view_sift); });
  return out;
}

// Steps 2-3: SIFT pairs against the best keyframes in turn, EPnP (or Kabsch) into the
// keyframe's frame, then into the model frame through the keyframe's pose.
LibraryCoarse library_coarse(const reg::ViewFeatures& sift, const reg::StandardLibrary& lib,
                             const std::vector<reg::RetrievalCandidate>& ranked,
                             const InspectParams& p) {
  LibraryCoarse out;
  out.reference_from_view.reason = "no keyframe gave a coarse pose";
  const int tries = std::min<int>(p.retrieval_candidates, static_cast<int>(ranked.size()));
  for (int k = 0; k < tries; ++k) {
    const reg::LibraryKeyframe& kf = lib.keyframes[static_cast<size_t>(ranked[k].index)];
    reg::TextureCoarseParams tp = p.library_coarse;
    if (!kf.camera) tp.method = reg::TexturePoseMethod::Kabsch3d;
    const reg::TextureCoarseResult r =
        reg::coarse_from_texture(sift, kf.sift, kf.camera ? *kf.camera : PosedDevice{}, tp);
    if (!r.registration.trustworthy()) {
      out.reference_from_view.reason = r.registration.reason;
      continue;
    }
    const Eigen::Isometry3d model_from_keyframe = kf.keyframe_from_model.inverse();
    out.reference_from_view = r.registration;
    out.reference_from_view.target_from_source =
        model_from_keyframe * r.registration.target_from_source;
    for (const auto& m : r.inliers) {
      out.view_points.push_back(sift.p_in_cloud[static_cast<size_t>(m.source)]);
      out.reference_points.push_back(model_from_keyframe *
                                     kf.sift.p_in_cloud[static_cast<size_t>(m.target)]);
    }
    out.keyframe_id = kf.id;
    out.matches = ranked[k].matches;
    return out;
  }
  return out;
}

// The fine pose must agree with the texture pairs (as in reg::register_views): ICP sliding on a
// nearly symmetric part is caught by the pairs, which do not slide.
void check_texture_agreement(ViewAlignment& a, const LibraryCoarse& c, const reg::View& view,
                             const reg::PairwiseParams& pp) {
  if (!a.result.trustworthy()) return;
  const std::optional<double> chi2 = reg::texture_contradiction(
      c.view_points, c.reference_points, c.reference_from_view.target_from_source,
      a.result.target_from_source, a.result.target_from_source * cloud::centroid(view.cloud), pp);
  if (chi2) {
    a.result.status = reg::RegistrationStatus::Ambiguous;
    a.result.reason = "the fine pose disagrees with the library's texture pairs (chi-square " +
                      std::to_string(*chi2) + "): the part may be nearly symmetric";
  }
}

ViewAlignment align_with_library_once(reg::View& view, const PreparedReference& ref,
                                      const std::vector<reg::RetrievalCandidate>& ranked,
                                      const reg::ViewFeatures& sift, const InspectParams& p) {
  ViewAlignment a;
  a.method = "library";
  const auto t0 = Clock::now();
  const LibraryCoarse c = library_coarse(sift, *ref.source->library, ranked, p);
  a.coarse_ms = ms_since(t0);
  a.keyframe_id = c.keyframe_id;
  a.retrieval_matches = c.matches;
  if (!c.reference_from_view.trustworthy()) {
    a.result = c.reference_from_view;
    a.result.status = reg::RegistrationStatus::Failed;
    return a;
  }
  const auto t1 = Clock::now();
  // The texture pairs stay in the fit: they hold the directions the surface alone leaves free
  // (an end cover turns about its axis without changing its shape).
  reg::IcpAnchors anchors;
  anchors.source = c.view_points;
  anchors.target = c.reference_points;
  a.result = reg::icp(view.cloud, *ref.icp_target, c.reference_from_view.target_from_source, p.icp,
                      p.texture_anchors ? anchors : reg::IcpAnchors{});
  a.fine_ms = ms_since(t1);
  check_texture_agreement(a, c, view, p.plain);
  return a;
}

// Half-scale SIFT first (fast); a view it cannot align is tried again at full scale, whose finer
// keypoints align some views the half scale cannot (4 of 192 in experiment inspection). The
// retrieval does not depend on the SIFT scale and is done once.
ViewAlignment align_with_library(reg::View& view, const PreparedReference& ref,
                                 const InspectParams& p) {
  const auto t0 = Clock::now();
  const ViewTextureFeatures f = view_texture_features(view, *ref.source->library, p);
  const double features_ms = ms_since(t0);
  ViewAlignment a = align_with_library_once(view, ref, f.ranked, f.sift, p);
  a.coarse_ms += features_ms;
  if (a.result.trustworthy() || !(p.view_sift.detect_scale < 1.0)) return a;
  const auto t1 = Clock::now();
  InspectParams full = p;
  full.view_sift.detect_scale = 1.0;
  const reg::ViewFeatures sift_full = reg::extract_features(view.cloud, full.view_sift);
  const double full_features_ms = ms_since(t1);
  ViewAlignment b = align_with_library_once(view, ref, f.ranked, sift_full, full);
  b.coarse_ms += a.coarse_ms + full_features_ms;
  b.fine_ms += a.fine_ms;
  return b.result.trustworthy() ? b : a;
}

ViewAlignment align_with_geometry(reg::View& view, const PreparedReference& ref,
                                  const InspectParams& p) {
  reg::View target = ref.fit_view;  // shares nothing mutable: register_views may add normals
  reg::PairwiseParams pp = p.plain;
  pp.coarse = reg::CoarseMethod::Geometry;
  pp.icp = p.icp;
  pp.geometry.target_symmetry = ref.symmetry;
  pp.estimate_target_axis = !ref.source->mesh;  // a mesh's symmetry was searched exactly
  // A mesh is the whole part: a pose spun about its axis moves the view's features onto surface
  // that refutes it (the near-axis check), which a partial view-to-view target cannot do. So a
  // weak spin alone does not make the pose untrusted here (plain end cover top views: condition
  // ratio 0.004-0.008, within 0.02 deg of the truth).
  if (ref.source->mesh) pp.min_condition_ratio_untextured = 0.0;
  const reg::PairwiseResult r =
      reg::register_views(view, target, pp, std::nullopt, ref.icp_target.get());
  ViewAlignment a;
  a.modulo_symmetry = !ref.symmetry.empty();
  a.method = r.coarse_method;
  a.result = r.result;
  a.coarse_ms = r.coarse_ms;
  a.fine_ms = r.fine_ms;
  return a;
}

}  // namespace

PreparedReference prepare_reference(const InspectionReference& ref, const InspectParams& params) {
  if (ref.fit_cloud.empty()) throw InputError("inspect: the reference has no points to fit to");
  PreparedReference p;
  p.source = &ref;
  p.icp_target = std::make_shared<const reg::IcpTarget>(ref.fit_cloud);
  p.deviation = ref.mesh ? Reference::from_mesh(*ref.mesh) : Reference::from_cloud(ref.fit_cloud);
  p.fit_view.name = ref.source.empty() ? std::string("reference") : ref.source;
  p.fit_view.cloud = ref.fit_cloud;
  if (ref.mesh) {
    SymmetrySearchParams sp = params.symmetry;
    sp.max_mismatch_area_mm2 = std::min(sp.max_mismatch_area_mm2, params.defects.min_area_mm2);
    p.symmetry = find_reference_symmetry(*ref.mesh, *p.deviation.mesh(), sp);
  }
  return p;
}

ViewAlignment align_view(reg::View& view, const PreparedReference& ref,
                         const InspectParams& params) {
  // A view without texture (a plain cloud) cannot use the library's images: its model is then
  // a plain reference like any other.
  const bool by_library = ref.source->library && view.has_texture();
  if (by_library && params.icp.method != reg::IcpMethod::Gicp)
    return align_with_library(view, ref, params);  // point-to-plane needs the target's normals only
  reg::ensure_normals(view);                       // FPFH and GICP need the view's own
  return by_library ? align_with_library(view, ref, params)
                    : align_with_geometry(view, ref, params);
}

}  // namespace inspect3d::inspect::detail
