// Per-view defects -> part defects: the same flaw seen in several views is one defect.
#include <algorithm>
#include <cmath>
#include <deque>
#include <numeric>

#include "inspect3d/cloud/kdtree.hpp"
#include "pipeline_internal.hpp"

namespace inspect3d::inspect::detail {

namespace {

struct Sighting {
  int view = 0;
  const Defect* defect = nullptr;
  const DefectFootprint* footprint = nullptr;
};

// Union of footprints: a point of a later sighting counts only when no earlier kept point lies
// within its own sample spacing (sqrt of its area): the earlier sighting already covers that
// spot, so overlapping sightings are not summed twice. Sets the defect's centroid (area-weighted),
// area, bounds and point count.
void apply_union(Defect& d, const std::vector<const DefectFootprint*>& prints) {
  std::vector<Eigen::Vector3d> kept;
  std::vector<Eigen::Vector3f> kept_local;  // float, about the first point, for the kd-tree
  std::vector<float> kept_area;
  for (const DefectFootprint* f : prints) {
    if (f->points.empty()) continue;
    const Eigen::Vector3d origin = kept.empty() ? f->points.front() : kept.front();
    std::vector<Eigen::Vector3f> added;  // appended after the loop: the tree views kept_local
    {
      const cloud::KdTree tree(kept_local);
      cloud::Neighbor nb;
      for (size_t i = 0; i < f->points.size(); ++i) {
        const Eigen::Vector3f q = (f->points[i] - origin).cast<float>();
        if (!tree.empty() && tree.nearest(q, nb) && nb.dist_sq < f->areas[i]) continue;
        kept.push_back(f->points[i]);
        added.push_back(q);
        kept_area.push_back(f->areas[i]);
      }
    }
    kept_local.insert(kept_local.end(), added.begin(), added.end());
  }
  if (kept.empty()) return;
  double area = 0.0;
  Eigen::Vector3d c = Eigen::Vector3d::Zero();
  Eigen::AlignedBox3d box;
  for (size_t k = 0; k < kept.size(); ++k) {
    area += kept_area[k];
    c += kept_area[k] * kept[k];
    box.extend(kept[k]);
  }
  d.centroid = c / area;
  d.area_mm2 = area;
  d.bounds = box;
  d.point_count = kept.size();
}

int find_root(std::vector<int>& parent, int i) {
  while (parent[static_cast<size_t>(i)] != i)
    i = parent[static_cast<size_t>(i)] =
        parent[static_cast<size_t>(parent[static_cast<size_t>(i)])];
  return i;
}

// Points of a view within `radius` of `centre` and their mean deviation.
struct Evidence {
  int points = 0;
  double mean = 0.0;
};

Evidence evidence(const ViewInspection& v, const Eigen::Vector3d& centre, double radius) {
  const PointCloud& c = v.deviation_cloud;
  const ScalarField* dev = c.scalar("deviation");
  Evidence e;
  if (!dev) return e;
  const Eigen::Vector3f local = (centre - c.origin).cast<float>();
  const float r2 = static_cast<float>(radius * radius);
  double sum = 0.0;
  for (size_t i = 0; i < c.size(); ++i) {
    if (!std::isfinite(dev->values[i]) || (c.positions[i] - local).squaredNorm() > r2) continue;
    sum += dev->values[i];
    ++e.points;
  }
  if (e.points > 0) e.mean = sum / e.points;
  return e;
}

// Trusted views that did not report the defect although they measured its place, and found it
// inside the band (with a mean less than half the defect's own: not a weaker sighting of it).
std::vector<int> contradicting_views(const PartDefect& pd, const std::vector<ViewInspection>& views,
                                     const InspectParams& p) {
  std::vector<int> out;
  const double radius = flaw_radius(pd.defect);
  for (const ViewInspection& v : views) {
    // A view posed only up to the reference's symmetry may look at a twin of the defect's place.
    if (!v.alignment.result.trustworthy() || v.alignment.modulo_symmetry ||
        std::binary_search(pd.views.begin(), pd.views.end(), v.index))
      continue;
    const Evidence e = evidence(v, pd.defect.centroid, radius);
    if (measured_clean(e.points, e.mean, pd.defect.mean_deviation.value, pd.tolerance,
                       p.contradiction_min_points))
      out.push_back(v.index);
  }
  return out;
}

// A sighting laid onto the part by its view's placement: its place, box and footprint.
struct Turned {
  Defect defect;
  DefectFootprint footprint;
};

Turned turned(const Sighting& s, const Eigen::Isometry3d& S) {
  Turned t{turned_defect(*s.defect, S), s.footprint ? *s.footprint : DefectFootprint{}};
  for (Eigen::Vector3d& x : t.footprint.points) x = S * x;
  return t;
}

// Every view's sightings laid onto the part by place_views (the turned copies live in `store`,
// which must outlive the result); `decided` per sighting: its view's placement was decided.
std::vector<Sighting> placed_sightings(const std::vector<ViewInspection>& views,
                                       const std::vector<ViewPlacement>& placement,
                                       std::deque<Turned>& store, std::vector<bool>& decided) {
  std::vector<Sighting> placed;
  for (size_t k = 0; k < views.size(); ++k) {
    const ViewInspection& v = views[k];
    const Eigen::Isometry3d& S = placement[k].part_from_reference;
    for (size_t i = 0; i < v.defects.size(); ++i) {
      Sighting s{v.index, &v.defects[i], i < v.footprints.size() ? &v.footprints[i] : nullptr};
      if (!S.isApprox(Eigen::Isometry3d::Identity())) {
        store.push_back(turned(s, S));
        s.defect = &store.back().defect;
        s.footprint = s.footprint ? &store.back().footprint : nullptr;
      }
      placed.push_back(s);
      decided.push_back(placement[k].decided);
    }
  }
  return placed;
}

// May the groups of sightings `a` and `b` be one flaw? Not when they hold two sightings of one
// view at different places, nor sightings of an undecided view together with another view's.
bool may_join(const std::vector<int>& a, const std::vector<int>& b, const std::vector<Sighting>& s,
              const std::vector<bool>& decided, double grow_mm) {
  for (int i : a)
    for (int j : b) {
      const Sighting &si = s[static_cast<size_t>(i)], &sj = s[static_cast<size_t>(j)];
      if (si.view == sj.view ? !same_flaw(*si.defect, *sj.defect, grow_mm)
                             : !decided[static_cast<size_t>(i)] || !decided[static_cast<size_t>(j)])
        return false;
    }
  return true;
}

// Groups of sightings that are one flaw: linked pairs (same_flaw) joined nearest first, a join
// refused when may_join forbids it. Returns each sighting's group root.
std::vector<int> group_sightings(const std::vector<Sighting>& s, const std::vector<bool>& decided,
                                 double grow_mm) {
  std::vector<std::pair<double, std::pair<int, int>>> links;
  for (size_t i = 0; i < s.size(); ++i)
    for (size_t j = i + 1; j < s.size(); ++j)
      if (same_flaw(*s[i].defect, *s[j].defect, grow_mm))
        links.push_back({(s[i].defect->centroid - s[j].defect->centroid).norm(),
                         {static_cast<int>(i), static_cast<int>(j)}});
  std::stable_sort(links.begin(), links.end(),
                   [](const auto& a, const auto& b) { return a.first < b.first; });
  std::vector<int> parent(s.size());
  std::iota(parent.begin(), parent.end(), 0);
  std::vector<std::vector<int>> members(s.size());
  for (size_t i = 0; i < s.size(); ++i) members[i] = {static_cast<int>(i)};
  for (const auto& [distance, pair] : links) {
    const int a = find_root(parent, pair.first), b = find_root(parent, pair.second);
    if (a == b || !may_join(members[static_cast<size_t>(a)], members[static_cast<size_t>(b)], s,
                            decided, grow_mm))
      continue;
    parent[static_cast<size_t>(a)] = b;
    auto& into = members[static_cast<size_t>(b)];
    into.insert(into.end(), members[static_cast<size_t>(a)].begin(),
                members[static_cast<size_t>(a)].end());
    members[static_cast<size_t>(a)].clear();
  }
  std::vector<int> root(s.size());
  for (size_t i = 0; i < s.size(); ++i) root[i] = find_root(parent, static_cast<int>(i));
  return root;
}

}  // namespace

bool same_flaw(const Defect& a, const Defect& b, double grow_mm) {
  if ((a.peak_deviation.value > 0) != (b.peak_deviation.value > 0)) return false;
  Eigen::AlignedBox3d ga = a.bounds, gb = b.bounds;
  const Eigen::Vector3d g = Eigen::Vector3d::Constant(grow_mm);
  ga.min() -= g, ga.max() += g;
  return ga.intersects(Eigen::AlignedBox3d(gb.min() - g, gb.max() + g));
}

void confirm_across_views(std::vector<PartDefect>& defects, std::vector<PartDefect>& artefacts,
                          const std::vector<ViewInspection>& views, const InspectParams& params) {
  std::vector<PartDefect> kept;
  for (PartDefect& pd : defects) {
    pd.contradicting_views = contradicting_views(pd, views, params);
    if (pd.contradicting_views.size() > pd.views.size())
      artefacts.push_back(std::move(pd));
    else
      kept.push_back(std::move(pd));
  }
  defects = std::move(kept);
  for (size_t i = 0; i < defects.size(); ++i) defects[i].defect.id = static_cast<int>(i) + 1;
}

std::vector<PartDefect> merge_part_defects(const std::vector<ViewInspection>& views,
                                           const InspectParams& params,
                                           const reg::SymmetryGroup& symmetry) {
  std::deque<Turned> turned_copies;
  std::vector<bool> decided;
  const std::vector<Sighting> s =
      placed_sightings(views, place_views(views, symmetry, params), turned_copies, decided);
  const std::vector<int> group = group_sightings(s, decided, params.merge_distance_mm);
  std::vector<PartDefect> out;
  std::vector<std::vector<const DefectFootprint*>> prints;
  std::vector<int> slot(s.size(), -1);
  for (size_t i = 0; i < s.size(); ++i) {
    const auto root = static_cast<size_t>(group[i]);
    if (slot[root] < 0) {
      slot[root] = static_cast<int>(out.size());
      out.emplace_back().defect = *s[i].defect;
      prints.emplace_back();
    }
    PartDefect& pd = out[static_cast<size_t>(slot[root])];
    if (s[i].footprint) prints[static_cast<size_t>(slot[root])].push_back(s[i].footprint);
    pd.views.push_back(s[i].view);
    // The best-measured sighting represents the flaw (smallest peak uncertainty: most points,
    // seen most squarely).
    if (s[i].defect->peak_deviation.sigma < pd.defect.peak_deviation.sigma)
      pd.defect = *s[i].defect;
  }
  for (size_t k = 0; k < out.size(); ++k) apply_union(out[k].defect, prints[k]);
  for (PartDefect& pd : out) {
    std::sort(pd.views.begin(), pd.views.end());
    pd.views.erase(std::unique(pd.views.begin(), pd.views.end()), pd.views.end());
    const ToleranceRegion* r = tolerance_region_at(params, pd.defect.centroid);
    pd.tolerance = r ? r->tolerance : params.tolerance;
    pd.region = r ? r->name : std::string();
    pd.verdict = decide(pd.defect, pd.tolerance, params.verdict);
  }
  std::stable_sort(out.begin(), out.end(), [](const PartDefect& a, const PartDefect& b) {
    return a.defect.area_mm2 > b.defect.area_mm2;
  });
  for (size_t i = 0; i < out.size(); ++i) out[i].defect.id = static_cast<int>(i) + 1;
  return out;
}

}  // namespace inspect3d::inspect::detail
