// The report's cameras: overview directions around the part, close-ups aimed at each defect
// along its estimated surface normal, and the circles and numbers that mark defects.
#include <Eigen/Eigenvalues>
#include <algorithm>
#include <array>
#include <cmath>
#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>
#include <string>

#include "inspect/report_painter.hpp"
#include "inspect3d/core/error.hpp"

namespace inspect3d::inspect {
namespace {

struct Side {
  const char* label;
  Eigen::Vector3d direction;  ///< viewing direction (camera -> part)
};

const std::array<Side, 14>& sides_list() {
  static const std::array<Side, 14> list = [] {
    std::array<Side, 14> s{{{"front (from -y)", {0, 1, 0}},
                            {"right (from +x)", {-1, 0, 0}},
                            {"back (from +y)", {0, -1, 0}},
                            {"left (from -x)", {1, 0, 0}},
                            {"top (from +z)", {0, 0, -1}},
                            {"bottom (from -z)", {0, 0, 1}}}};
    const char* corner_labels[8] = {"iso (+x -y +z)", "iso (+x +y +z)", "iso (-x +y +z)",
                                    "iso (-x -y +z)", "iso (+x -y -z)", "iso (+x +y -z)",
                                    "iso (-x +y -z)", "iso (-x -y -z)"};
    const int signs[8][3] = {{1, -1, 1},  {1, 1, 1},  {-1, 1, 1},  {-1, -1, 1},
                             {1, -1, -1}, {1, 1, -1}, {-1, 1, -1}, {-1, -1, -1}};
    for (int k = 0; k < 8; ++k)
      s[6 + k] = {corner_labels[k],
                  -Eigen::Vector3d(signs[k][0], signs[k][1], signs[k][2]).normalized()};
    return s;
  }();
  return list;
}

/// The unit vector of the world axes least parallel to `dir`, made perpendicular to it (z
/// preferred, so side views stand upright).
Eigen::Vector3d up_for(const Eigen::Vector3d& dir) {
  Eigen::Vector3d up =
      std::abs(dir.z()) < 0.9 ? Eigen::Vector3d::UnitZ() : Eigen::Vector3d::UnitY();
  return (up - dir * dir.dot(up)).normalized();
}

void check_size(int size_px, const char* field) {
  if (size_px < 16 || size_px > 4096)
    throw input_error("report params", field,
                      std::to_string(size_px) + " must be in 16..4096 pixels");
}

double defect_half_size(const Defect& d) {
  if (!d.bounds.isEmpty() && d.bounds.diagonal().allFinite())
    return 0.5 * d.bounds.diagonal().norm();
  return std::sqrt(std::max(d.area_mm2, 0.0) / M_PI);  // a disc of the same area
}

/// Draws a ring (white halo under magenta) and, when `label` is not empty, the id beside it.
void mark(Picture& pic, const Eigen::Vector2d& uv, double radius_px, const std::string& label) {
  cv::Mat img(pic.height, pic.width, CV_8UC3, pic.pixels.data());  // RGB order, shared memory
  const cv::Point c(int(std::lround(uv.x())), int(std::lround(uv.y())));
  const int r = std::max(6, int(std::lround(radius_px)));
  cv::circle(img, c, r, cv::Scalar(255, 255, 255), 4, cv::LINE_AA);
  cv::circle(img, c, r, cv::Scalar(230, 0, 230), 2, cv::LINE_AA);
  if (label.empty()) return;
  const cv::Point at(c.x + int(0.75 * r) + 2, c.y - int(0.75 * r) - 2);
  cv::putText(img, label, at, cv::FONT_HERSHEY_SIMPLEX, 0.5, cv::Scalar(255, 255, 255), 3,
              cv::LINE_AA);
  cv::putText(img, label, at, cv::FONT_HERSHEY_SIMPLEX, 0.5, cv::Scalar(0, 0, 0), 1, cv::LINE_AA);
}

/// True when the surface drawn within 2 pixels of uv is at the defect's depth (not hidden).
bool visible(const RenderedPicture& r, const Eigen::Vector2d& uv, float depth, double tol_mm) {
  const int cx = int(std::lround(uv.x())), cy = int(std::lround(uv.y()));
  for (int y = cy - 2; y <= cy + 2; ++y)
    for (int x = cx - 2; x <= cx + 2; ++x) {
      if (x < 0 || y < 0 || x >= r.picture.width || y >= r.picture.height) continue;
      if (std::abs(r.depth[size_t(y) * r.picture.width + x] - depth) <= tol_mm) return true;
    }
  return false;
}

}  // namespace

/// Surface normal at a defect: the least-variance axis of the measured points around it (PCA),
/// turned along the measured normals when the cloud has them, else away from the part's centre.
Eigen::Vector3d DeviationPainter::Impl::defect_normal(const Defect& d, double half) const {
  const PointCloud& cloud = result.combined;
  std::vector<cloud::Neighbor> nb;
  const Eigen::Vector3f q = (d.centroid - cloud.origin).cast<float>();
  tree->radius(q, float(std::max(half, 4.0 * spacing_mm)), nb);
  Eigen::Vector3d outward = d.centroid - centre;
  if (outward.norm() < 1e-9) outward = Eigen::Vector3d::UnitZ();
  if (nb.size() < 3) return outward.normalized();
  Eigen::Vector3d mean = Eigen::Vector3d::Zero(), nsum = Eigen::Vector3d::Zero();
  for (const auto& n : nb) mean += cloud.positions[n.index].cast<double>();
  mean /= double(nb.size());
  Eigen::Matrix3d cov = Eigen::Matrix3d::Zero();
  for (const auto& n : nb) {
    const Eigen::Vector3d e = cloud.positions[n.index].cast<double>() - mean;
    cov += e * e.transpose();
    if (cloud.has_normals()) nsum += cloud.normals[n.index].cast<double>();
  }
  Eigen::Vector3d normal =
      Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(cov).eigenvectors().col(0);
  const Eigen::Vector3d facing = nsum.norm() > 1e-9 ? nsum : outward;
  return normal.dot(facing) < 0 ? Eigen::Vector3d(-normal) : normal;
}

DeviationPainter::DeviationPainter(const InspectionResult& result,
                                   const InspectionReference& reference,
                                   const InspectParams& params, const ColourMap& colours)
    : impl_(std::make_unique<Impl>(result, reference, params, colours)) {}
DeviationPainter::~DeviationPainter() = default;

double DeviationPainter::point_spacing_mm() const { return impl_->spacing_mm; }

Picture DeviationPainter::render(const OrthoView& view, int size_px) const {
  check_size(size_px, "picture size");
  return impl_->render(view, size_px).picture;
}

OrthoView DeviationPainter::overview_view(int k) const {
  const Side& side = sides_list().at(size_t(k));
  OrthoView v;
  v.centre = impl_->centre;
  v.direction = side.direction;
  v.up = up_for(side.direction);
  v.half_width_mm = 1.05 * impl_->radius_mm;
  v.near_mm = 2.0 * impl_->radius_mm + 1.0;
  return v;
}

std::vector<Picture> DeviationPainter::overviews(int sides, int size_px) const {
  if (sides < 1 || sides > int(sides_list().size()))
    throw input_error("report params", "sides", std::to_string(sides) + " must be in 1..14");
  check_size(size_px, "picture_size_px");
  std::vector<Picture> out;
  for (int k = 0; k < sides; ++k) {
    const OrthoView view = overview_view(k);
    RenderedPicture r = impl_->render(view, size_px);
    r.picture.label = sides_list()[size_t(k)].label;
    const double pix = 2.0 * view.half_width_mm / size_px;
    for (const PartDefect& pd : impl_->result.defects) {
      const Defect& d = pd.defect;
      const Eigen::Vector2d uv = view.project(d.centroid, size_px);
      const float depth = float((d.centroid - view.centre).dot(view.direction));
      const double half = defect_half_size(d);
      // Marked only where its surface faces the camera within ~75 degrees: seen edge-on at a
      // silhouette it is a line of pixels, and a ring there points at nothing legible.
      if (impl_->defect_normal(d, half).dot(-view.direction) < 0.25) continue;
      if (!visible(r, uv, depth, std::max({1.0, half, 3.0 * impl_->spacing_mm}))) continue;
      mark(r.picture, uv, half / pix + 4.0, std::to_string(d.id));
      r.picture.marked_defects.push_back(d.id);
    }
    out.push_back(std::move(r.picture));
  }
  return out;
}

Picture DeviationPainter::closeup(const PartDefect& defect, int size_px) const {
  check_size(size_px, "closeup_size_px");
  const Defect& d = defect.defect;
  const double half = defect_half_size(d);
  const Eigen::Vector3d normal = impl_->defect_normal(d, half);
  OrthoView view;
  view.centre = d.centroid;
  view.direction = -normal;
  view.up = up_for(view.direction);
  view.half_width_mm = std::max(2.0, 1.6 * half);
  view.near_mm = std::max(3.0 * view.half_width_mm, 3.0);
  Picture pic = impl_->render(view, size_px).picture;
  mark(pic, view.project(d.centroid, size_px), half * size_px / (2.0 * view.half_width_mm) + 4.0,
       "");
  pic.label = "defect " + std::to_string(d.id);
  pic.marked_defects.push_back(d.id);
  return pic;
}

}  // namespace inspect3d::inspect
