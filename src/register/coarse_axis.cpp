#include "inspect3d/register/coarse_axis.hpp"

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include "inspect3d/core/error.hpp"

namespace inspect3d::reg {
namespace {

// (distance along the axis, distance from it) of a point, mm.
Eigen::Vector2d profile_coordinates(const Eigen::Vector3d& p, const SymmetryAxis& axis) {
  const Eigen::Vector3d v = p - axis.point;
  const double z = axis.direction.dot(v);
  return {z, (v - z * axis.direction).norm()};
}

// Every k-th usable point, at most `max_points`, as profile coordinates about `axis`.
std::vector<Eigen::Vector2d> profile(const PointCloud& c, const SymmetryAxis& axis,
                                     int max_points) {
  std::vector<size_t> usable;
  for (size_t i = 0; i < c.size(); ++i)
    if (c.is_valid(i) && c.positions[i].allFinite()) usable.push_back(i);
  const size_t step = std::max<size_t>(1, usable.size() / static_cast<size_t>(max_points));
  std::vector<Eigen::Vector2d> out;
  for (size_t k = 0; k < usable.size(); k += step)
    out.push_back(profile_coordinates(c.origin + c.positions[usable[k]].cast<double>(), axis));
  return out;
}

// The target's profile as an occupancy image, each occupied cell grown by one cell so that a
// profile a fraction of a cell off still lands on it.
struct ProfileImage {
  double bin = 0, z0 = 0;
  int nz = 0, nr = 0;
  std::vector<std::uint8_t> cells;

  [[nodiscard]] bool occupied(int iz, int ir) const {
    return iz >= 0 && iz < nz && ir >= 0 && ir < nr &&
           cells[static_cast<size_t>(iz) * static_cast<size_t>(nr) + static_cast<size_t>(ir)];
  }
};

ProfileImage profile_image(const std::vector<Eigen::Vector2d>& pts, double bin) {
  ProfileImage img;
  double zmin = pts.front().x(), zmax = zmin, rmax = 0;
  for (const Eigen::Vector2d& p : pts) {
    zmin = std::min(zmin, p.x());
    zmax = std::max(zmax, p.x());
    rmax = std::max(rmax, p.y());
  }
  // At most ~4000 cells a side (16 M in all): a part metres long gets coarser cells.
  bin = std::max({bin, (zmax - zmin) / 4000.0, rmax / 4000.0});
  img.bin = bin;
  img.z0 = zmin - 2 * bin;
  img.nz = static_cast<int>((zmax - img.z0) / bin) + 3;
  img.nr = static_cast<int>(rmax / bin) + 3;
  img.cells.assign(static_cast<size_t>(img.nz) * static_cast<size_t>(img.nr), 0);
  for (const Eigen::Vector2d& p : pts) {
    const int iz = static_cast<int>((p.x() - img.z0) / bin);
    const int ir = static_cast<int>(p.y() / bin);
    for (int dz = -1; dz <= 1; ++dz)
      for (int dr = -1; dr <= 1; ++dr) {
        const int z = iz + dz, r = ir + dr;
        if (z >= 0 && z < img.nz && r >= 0 && r < img.nr)
          img.cells[static_cast<size_t>(z) * static_cast<size_t>(img.nr) + static_cast<size_t>(r)] =
              1;
      }
  }
  return img;
}

struct Offset {
  double score = 0, shift_mm = 0;
};

// Fraction of the view's profile on the target's for every shift along the axis, in cells.
std::vector<Offset> scores_by_shift(const std::vector<Eigen::Vector2d>& view,
                                    const ProfileImage& target) {
  double zmin = view.front().x(), zmax = zmin;
  for (const Eigen::Vector2d& p : view) {
    zmin = std::min(zmin, p.x());
    zmax = std::max(zmax, p.x());
  }
  std::vector<std::pair<int, int>> cells;
  for (const Eigen::Vector2d& p : view)
    cells.emplace_back(static_cast<int>(std::floor((p.x() - zmin) / target.bin)),
                       static_cast<int>(p.y() / target.bin));
  // Shift s puts the view's lowest cell at target cell s: every overlap of the two z ranges.
  const int span = static_cast<int>((zmax - zmin) / target.bin) + 1;
  std::vector<Offset> out;
  for (int s = -span; s < target.nz; ++s) {
    int hits = 0;
    for (const auto& [iz, ir] : cells) hits += target.occupied(iz + s, ir);
    out.push_back({static_cast<double>(hits) / static_cast<double>(cells.size()),
                   target.z0 + (s + 0.5) * target.bin - zmin});
  }
  return out;
}

// Rotation taking direction a onto b (unit vectors), the half-turn about a perpendicular for
// opposite ones.
Eigen::Matrix3d rotation_onto(const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  return Eigen::Quaterniond::FromTwoVectors(a, b).toRotationMatrix();
}

void check(const PointCloud& c, const SymmetryAxis& a, const char* which,
           const AxisCoarseParams& p) {
  if (c.count_valid() == 0) throw InputError(std::string("coarse_from_axes: empty ") + which);
  if (!a.point.allFinite() || !(std::abs(a.direction.norm() - 1.0) < 1e-6))
    throw InputError(std::string("coarse_from_axes: the ") + which +
                     " axis needs a finite point and a unit direction");
  if (!(p.bin_mm > 0) || p.max_source_points < 1 || p.max_target_points < 1 ||
      !(p.min_score >= 0 && p.min_score <= 1) || !(p.runner_up_ratio > 0))
    throw InputError(
        "coarse_from_axes: bin_mm must be > 0, point counts >= 1, min_score in "
        "[0, 1] and runner_up_ratio > 0");
}

}  // namespace

AxisCoarseResult coarse_from_axes(const PointCloud& source, const SymmetryAxis& source_axis,
                                  const PointCloud& target, const SymmetryAxis& target_axis,
                                  const AxisCoarseParams& p) {
  check(source, source_axis, "source", p);
  check(target, target_axis, "target", p);
  const ProfileImage image =
      profile_image(profile(target, target_axis, p.max_target_points), p.bin_mm);
  struct Candidate {
    double score = 0;
    Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
    int sign = 1;
    double shift = 0;
  };
  std::vector<Candidate> all;
  for (int sign : {1, -1}) {
    // The source's axis laid on the target's, pointing the `sign` way.
    Eigen::Isometry3d onto = Eigen::Isometry3d::Identity();
    onto.linear() = rotation_onto(sign * source_axis.direction, target_axis.direction);
    onto.translation() = target_axis.point - onto.linear() * source_axis.point;
    std::vector<Eigen::Vector2d> view;
    for (const Eigen::Vector2d& q : profile(source, source_axis, p.max_source_points))
      view.emplace_back(sign * q.x(), q.y());  // the same profile, seen along the laid axis
    for (const Offset& o : scores_by_shift(view, image))
      all.push_back({o.score, Eigen::Translation3d(o.shift_mm * target_axis.direction) * onto, sign,
                     o.shift_mm});
  }
  AxisCoarseResult out;
  const auto best = std::max_element(
      all.begin(), all.end(), [](const auto& a, const auto& b) { return a.score < b.score; });
  out.best_score = best->score;
  // The best answer far from it: the other direction, or a shift more than 2 mm away.
  const Candidate* second = nullptr;
  for (const Candidate& c : all)
    if ((c.sign != best->sign || std::abs(c.shift - best->shift) > 2.0) &&
        (!second || c.score > second->score))
      second = &c;
  if (second) out.second_score = second->score;
  RegistrationResult& r = out.registration;
  r.target_from_source = best->pose;
  r.fitness = best->score;
  if (best->score < p.min_score) {
    r.status = RegistrationStatus::Failed;
    r.reason = "the view's profile about its axis fits the target's nowhere (best " +
               std::to_string(best->score) + " of its cells, " + std::to_string(p.min_score) +
               " needed)";
    return out;
  }
  r.status = RegistrationStatus::Ok;
  if (second && second->score >= p.runner_up_ratio * best->score) out.runner_up = second->pose;
  return out;
}

}  // namespace inspect3d::reg
