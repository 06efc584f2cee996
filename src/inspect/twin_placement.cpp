// Where on the part a view posed only up to the reference's symmetry saw its flaws: one symmetry
// motion per view, chosen by the evidence of all its sightings and of what it measured clean.
//
// A view aligned by geometry on a symmetric reference is posed on one of its twins (S * truth),
// and every twin gives the same deviations, so the view's sightings lie on the part only up to
// S. To merge sightings over views, each view's twin relative to the others must be chosen. Its
// sightings alone cannot choose it when the flaws themselves are nearly symmetric (two dents at
// near-twin places: a wrong twin lays each onto the other as well as the right twin lays each onto
// itself). What the view measured inside the band can: under a wrong twin a flaw other views
// placed falls where this view saw nothing (or this view's flaw where another saw nothing).
// So a motion S is scored by its conflicts (placed flaws whose place the view measured clean,
// sightings laid where a placed view measured clean, two sightings of the view laid onto one flaw)
// and its matches (sightings laid onto placed flaws); the view takes S only when S alone has the
// fewest conflicts and then the most matches. A view for which no motion is the only such choice
// stays undecided: its sightings are merged with no other view's (a flaw may then be reported
// twice, at twin places, rather than two flaws as one).
#include <algorithm>
#include <memory>
#include <optional>

#include "inspect3d/cloud/kdtree.hpp"
#include "pipeline_internal.hpp"

namespace inspect3d::inspect::detail {

namespace {

// A view's measured points, searchable: did it measure a place, and what did it find there?
class MeasuredPlaces {
 public:
  explicit MeasuredPlaces(const ViewInspection& v)
      : cloud_(v.deviation_cloud),
        dev_(v.deviation_cloud.scalar("deviation")),
        tree_(v.deviation_cloud.positions, v.deviation_cloud.valid) {}

  // Whether the view measured `place` (reference frame of the view's own pose) clean: its points
  // within `radius` by detail::measured_clean (contradicting_views' rule).
  [[nodiscard]] bool measured_clean(const Eigen::Vector3d& place, double radius, double defect_mean,
                                    const ToleranceBand& band, int min_points) const {
    if (!dev_ || tree_.empty()) return false;
    tree_.radius((place - cloud_.origin).cast<float>(), static_cast<float>(radius), near_);
    double sum = 0.0;
    int n = 0;
    for (const cloud::Neighbor& nb : near_) {
      const float d = dev_->values[nb.index];
      if (!std::isfinite(d)) continue;
      sum += d;
      ++n;
    }
    return n > 0 && detail::measured_clean(n, sum / n, defect_mean, band, min_points);
  }

 private:
  const PointCloud& cloud_;
  const ScalarField* dev_;
  cloud::KdTree tree_;
  mutable std::vector<cloud::Neighbor> near_;
};

struct Score {
  int conflicts = 0, matches = 0;
  bool operator==(const Score&) const = default;
  [[nodiscard]] bool better_than(const Score& o) const {
    return conflicts != o.conflicts ? conflicts < o.conflicts : matches > o.matches;
  }
};

// A placed sighting: the defect on the part (turned by its view's motion) and its view.
struct PlacedFlaw {
  Defect defect;
  int view = 0;
};

class Placer {
 public:
  Placer(const std::vector<ViewInspection>& views, const InspectParams& p) : views_(views), p_(p) {
    for (const ViewInspection& v : views) measured_.push_back(std::make_unique<MeasuredPlaces>(v));
  }

  void place(size_t view, const Eigen::Isometry3d& S) {
    placed_views_.push_back({view, S});
    for (const Defect& d : views_[view].defects)
      flaws_.push_back({turned_defect(d, S), static_cast<int>(view)});
  }

  [[nodiscard]] Score score(size_t view, const Eigen::Isometry3d& S) const {
    const ViewInspection& v = views_[view];
    Score s;
    std::vector<int> taken(flaws_.size(), -1);  // which of the view's sightings met each flaw
    for (size_t k = 0; k < v.defects.size(); ++k) {
      const Defect d = turned_defect(v.defects[k], S);
      bool met = false;
      for (size_t f = 0; f < flaws_.size(); ++f) {
        if (!same_flaw(d, flaws_[f].defect, p_.merge_distance_mm)) continue;
        met = true;
        const int other = taken[f];
        if (other >= 0 &&
            !same_flaw(v.defects[static_cast<size_t>(other)], v.defects[k], p_.merge_distance_mm))
          ++s.conflicts;  // two places of one view laid onto one flaw
        taken[f] = static_cast<int>(k);
      }
      if (met) {
        ++s.matches;
      } else if (placed_view_measured_clean(d)) {
        ++s.conflicts;
      }
    }
    const Eigen::Isometry3d view_from_part = S.inverse();
    for (size_t f = 0; f < flaws_.size(); ++f) {
      const Defect& d = flaws_[f].defect;
      if (taken[f] < 0 && measured_[view]->measured_clean(
                              view_from_part * d.centroid, flaw_radius(d), d.mean_deviation.value,
                              p_.tolerance, p_.contradiction_min_points))
        ++s.conflicts;
    }
    return s;
  }

  [[nodiscard]] bool anything_placed() const { return !placed_views_.empty(); }

 private:
  // A placed view measured the place of `d` (on the part) inside the band.
  [[nodiscard]] bool placed_view_measured_clean(const Defect& d) const {
    for (const auto& [w, S] : placed_views_)
      if (measured_[w]->measured_clean(S.inverse() * d.centroid, flaw_radius(d),
                                       d.mean_deviation.value, p_.tolerance,
                                       p_.contradiction_min_points))
        return true;
    return false;
  }

  const std::vector<ViewInspection>& views_;
  const InspectParams& p_;
  std::vector<std::unique_ptr<MeasuredPlaces>> measured_;
  std::vector<std::pair<size_t, Eigen::Isometry3d>> placed_views_;
  std::vector<PlacedFlaw> flaws_;
};

// The motion that alone scores best for the view, if one does.
std::optional<std::pair<Eigen::Isometry3d, Score>> only_best(
    const Placer& placer, size_t view, const std::vector<Eigen::Isometry3d>& motions) {
  std::optional<std::pair<Eigen::Isometry3d, Score>> best;
  bool tied = false;
  for (const Eigen::Isometry3d& S : motions) {
    const Score s = placer.score(view, S);
    if (!best || s.better_than(best->second)) {
      best = {S, s};
      tied = false;
    } else if (s == best->second) {
      tied = true;
    }
  }
  if (tied) return std::nullopt;
  return best;
}

}  // namespace

Defect turned_defect(const Defect& d, const Eigen::Isometry3d& S) {
  Defect t = d;
  t.centroid = S * d.centroid;
  Eigen::AlignedBox3d box;
  for (int c = 0; c < 8; ++c)
    box.extend(S * d.bounds.corner(static_cast<Eigen::AlignedBox3d::CornerType>(c)));
  t.bounds = box;
  return t;
}

double flaw_radius(const Defect& d) { return std::max(0.5, std::sqrt(d.area_mm2 / M_PI)); }

bool measured_clean(int points, double mean, double flaw_mean, const ToleranceBand& band,
                    int min_points) {
  return points >= min_points && mean > band.lower_mm && mean < band.upper_mm &&
         std::abs(mean) < 0.5 * std::abs(flaw_mean);
}

std::vector<ViewPlacement> place_views(const std::vector<ViewInspection>& views,
                                       const reg::SymmetryGroup& symmetry,
                                       const InspectParams& params) {
  std::vector<ViewPlacement> out(views.size());
  std::vector<size_t> absolute, pending;
  for (size_t k = 0; k < views.size(); ++k) {
    const ViewInspection& v = views[k];
    if (!v.alignment.modulo_symmetry || symmetry.motions.empty())
      absolute.push_back(k);  // the part's own frame
    else if (v.alignment.result.trustworthy())
      pending.push_back(k);
  }
  if (pending.empty()) return out;  // nothing to choose (and no search trees to build)
  Placer placer(views, params);
  for (size_t k : absolute) placer.place(k, Eigen::Isometry3d::Identity());
  std::vector<Eigen::Isometry3d> motions{Eigen::Isometry3d::Identity()};
  motions.insert(motions.end(), symmetry.motions.begin(), symmetry.motions.end());
  if (!placer.anything_placed()) {
    // The frame is the view that saw most flaws (the first of them): its twin is the part's.
    const auto anchor = std::max_element(pending.begin(), pending.end(), [&](size_t a, size_t b) {
      return views[a].defects.size() < views[b].defects.size();
    });
    placer.place(*anchor, Eigen::Isometry3d::Identity());
    pending.erase(anchor);
  }
  // Greedy: each round places the decided view with the most matches (the strongest evidence),
  // so that views decided later are judged against all that the earlier ones measured.
  while (!pending.empty()) {
    std::optional<size_t> pick;
    std::pair<Eigen::Isometry3d, Score> pick_choice;
    for (size_t i = 0; i < pending.size(); ++i) {
      const auto choice = only_best(placer, pending[i], motions);
      if (choice && (!pick || choice->second.matches > pick_choice.second.matches))
        pick = i, pick_choice = *choice;
    }
    if (!pick) break;
    const size_t view = pending[*pick];
    out[view].part_from_reference = pick_choice.first;
    placer.place(view, pick_choice.first);
    pending.erase(pending.begin() + static_cast<std::ptrdiff_t>(*pick));
  }
  for (size_t view : pending) out[view].decided = false;
  return out;
}

}  // namespace inspect3d::inspect::detail
