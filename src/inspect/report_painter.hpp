#pragma once
// DeviationPainter's state, shared by report_render.cpp (rendering) and report_views.cpp
// (cameras, markers, close-ups). Not part of the public API.
#include <memory>
#include <vector>

#include "inspect3d/cloud/kdtree.hpp"
#include "inspect3d/inspect/report.hpp"
#include "inspect3d/sim/raycaster.hpp"
#include "inspect3d/sim/scene.hpp"

namespace inspect3d::inspect {

/// A rendered picture and, per pixel, the depth of what it shows along the view direction (mm
/// from the view centre; +inf where nothing was hit), for the markers' visibility test.
struct RenderedPicture {
  Picture picture;
  std::vector<float> depth;
};

struct DeviationPainter::Impl {
  const InspectionResult& result;
  const InspectParams& params;
  ColourMap colours;
  sim::Scene scene;                          ///< the reference mesh (empty for a cloud)
  std::unique_ptr<sim::Raycaster> caster;    ///< null for a cloud reference
  std::vector<std::uint8_t> with_deviation;  ///< combined points that have one (kd-tree mask)
  std::unique_ptr<cloud::KdTree> tree;       ///< over those points
  std::vector<Rgb> point_colour;             ///< colour-map colour per combined point
  std::vector<float> abs_deviation;          ///< |deviation| per combined point (0 when none)
  double spacing_mm = 1.0;                   ///< median nearest-neighbour distance
  Eigen::Vector3d centre = Eigen::Vector3d::Zero();  ///< of the part's bounding sphere
  double radius_mm = 1.0;

  Impl(const InspectionResult& r, const InspectionReference& ref, const InspectParams& p,
       const ColourMap& c);
  [[nodiscard]] RenderedPicture render(const OrthoView& view, int size_px) const;
  [[nodiscard]] RenderedPicture raycast(const OrthoView& view, int size_px) const;
  [[nodiscard]] RenderedPicture splat(const OrthoView& view, int size_px) const;
  /// Colour of the measured point that represents reference-frame point p; grey when none.
  /// Surface normal at a defect (report_views.cpp), `half` = the defect's half size, mm.
  [[nodiscard]] Eigen::Vector3d defect_normal(const Defect& d, double half) const;
  [[nodiscard]] Rgb colour_near(const Eigen::Vector3d& p) const;
};

}  // namespace inspect3d::inspect
