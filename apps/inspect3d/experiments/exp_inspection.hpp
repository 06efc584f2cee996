#pragma once
// The inspection experiment's defects: where they go on a clean part (seeded, on surfaces a view
// can see, apart from each other, away from sharp edges except the chip) and what the inspection
// should measure for each, taken from the defective mesh itself rather than from the formulas.
#include <Eigen/Geometry>
#include <cstdint>
#include <nlohmann/json.hpp>
#include <ostream>
#include <string>
#include <vector>

#include "inspect3d/core/mesh.hpp"
#include "inspect3d/inspect/pipeline.hpp"
#include "inspect3d/sim/defects.hpp"
#include "inspect3d/sim/scene.hpp"

namespace inspect3d::cli::exp {

/// One defect placed on the part, in the part's (CAD) frame.
struct PlacedDefect {
  sim::DefectSpec spec;
  std::string type;                                   ///< sim::defect_type_name
  Eigen::Vector3d centre = Eigen::Vector3d::Zero();   ///< on the nominal surface, mm
  Eigen::Vector3d normal = Eigen::Vector3d::UnitZ();  ///< outward (chip: -direction)
  double extent_mm = 0.0;           ///< radius of a ball about `centre` holding the whole defect
  double footprint_area_mm2 = 0.0;  ///< nominal area: pi a b, pi r^2, length x width
  double centre_shift_mm = 0.0;     ///< the surface move at `centre` along `normal` (signed)
  bool at_edge = false;             ///< a chip placed across an edge
};

/// Defects of one seed: 2 pasted 0.1 mm patches, 2 dents (0.05-0.15 mm deep, r 1.5-2.5 mm), a
/// 6 x 0.3 mm scratch 0.05 mm deep, and a chip (ball r 1.0-1.5 mm) across an edge (odd seeds) or
/// on a face. Each centre is a random area-uniform surface point whose normal ray leaves the part
/// (an outside surface); the others also need a flat neighbourhood (normals within 20 deg, the
/// surface within 0.4 mm of the tangent plane out to extent + 0.5 mm). Centres are >= 6 mm and
/// >= the two extents + 2 mm apart. Throws std::runtime_error if no spot can be found.
[[nodiscard]] std::vector<PlacedDefect> place_defects(const sim::Scene& clean, std::uint64_t seed);

/// What the defective mesh says about one defect, measured against the clean mesh with the same
/// signed point-to-mesh distance the inspection uses.
struct DefectTruthFigures {
  double peak_mm = 0.0;  ///< extreme signed distance of the defective vertices (sign of height)
  double area_over_tolerance_mm2 = 0.0;  ///< area whose |distance| > tolerance (same sign)
  double area_over_threshold_mm2 = 0.0;  ///< area whose |distance| > `threshold_mm`
  /// Area-weighted centroid of the part beyond tolerance, on the defective surface (what a
  /// defect's centroid estimates); the nominal centre when no part is beyond tolerance.
  Eigen::Vector3d region_centroid = Eigen::Vector3d::Zero();
};

/// Figures of `d` from `defective` (the merged defective mesh) against `clean` (merged clean).
[[nodiscard]] std::vector<DefectTruthFigures> measure_truth(const std::vector<PlacedDefect>& d,
                                                            const TriangleMesh& clean,
                                                            const TriangleMesh& defective,
                                                            double tolerance_mm,
                                                            double threshold_mm);

// ---- Scores (exp_inspection.cpp fills them, exp_inspection_report.cpp sums them up) ----------

/// One truth defect against the part defects of its run.
struct DefectScore {
  PlacedDefect placed;
  DefectTruthFigures truth;
  int views_seen = 0;        ///< views with a point within 0.3 mm of the (moved) centre
  std::vector<int> seen_by;  ///< those views' indices
  int seen_aligned_ok = 0;   ///< of them, views aligned Ok (only those are measured)
  bool detectable = false;  ///< the brief's rule: seen, |peak| >= 3 sigma_scan, footprint >= 2 mm^2
  bool inspectable = false;  ///< seen and >= 2 mm^2 beyond tolerance + 3 sigma of a 5x5 mean
  bool detected = false;
  /// Matched through a twin of its measured place under the reference's symmetry (a plain
  /// symmetric part, views posed modulo the symmetry): found, at a symmetric copy of its spot.
  bool at_twin = false;
  /// Its best part defect is also another truth defect's best: two flaws reported as one (on a
  /// symmetric plain part, sightings of two flaws that are near-twins of each other merge).
  bool shared = false;
  int best_part_defect = -1;  ///< index into InspectionResult::defects
  /// Not found, but a defect the pipeline set aside as a view artefact (contradicted by more
  /// trusted views than saw it: InspectionResult::view_artefacts) matches it.
  bool in_view_artefacts = false;
  int matches = 0;                       ///< part defects matched to it (> 1: split)
  double centroid_error_mm = 0;          ///< to the truth region's centroid (DefectTruthFigures)
  double centroid_lateral_error_mm = 0;  ///< to the nominal centre, in its tangent plane
  double peak_mm = 0, peak_sigma_mm = 0, peak_error_um = 0;
  double area_mm2 = 0;   ///< measured (the part defect's best sighting)
  int sightings = 0;     ///< views whose defects merged into the part defect
  bool peak_ok = false;  ///< |peak - truth| <= 5 um + 5 % of the truth peak
  std::string kind;      ///< measured inspect::DefectKind
};

/// One inspect_views run (defective or clean part).
struct RunScore {
  std::string verdict;
  int part_defects = 0, false_defects = 0, views = 0, views_ok = 0;
  int view_artefacts = 0;                 ///< InspectionResult::view_artefacts (not judged)
  std::vector<double> rot_deg, trans_um;  ///< true alignment errors of the views aligned Ok
  int ok_but_wrong = 0;  ///< views aligned Ok whose true error is > 0.1 deg or > 30 um
  /// Those views, one object each (index, method, true errors, fitness, rms): the worst outcome,
  /// kept so that each can be rerun and looked at.
  nlohmann::json wrong_views = nlohmann::json::array();
  nlohmann::json statuses = nlohmann::json::object();      ///< views per alignment status
  nlohmann::json view_statuses = nlohmann::json::array();  ///< each view's, in view order
  double ms_per_view = 0;
  double coverage = 0;  ///< fraction of the reference inspected by the trusted views
};

/// One part, one seed.
struct PartRun {
  std::string part;       ///< JSON key: "end_cover", "bunny" (textured), "end_cover_plain", ...
  std::string case_name;  ///< the experiment case: "end_cover_textured", "bunny_plain", ...
  bool textured = true;   ///< speckle-printed part and library reference; else plain + mesh
  std::string reference_symmetry;  ///< InspectionResult::reference_symmetry.description
  unsigned seed = 0;
  double noise_sigma_mm = 0;  ///< median of the views' median "uncertainty"
  std::vector<DefectScore> defects;
  RunScore defective, clean;
};

// ---- Scoring (exp_inspection_score.cpp) ----------------------------------------------------

/// A part defect matches a truth defect of the same sign within max(this, the defect's extent).
constexpr double kMatchRadiusMm = 1.5;

/// Verdict, alignment (views Ok, true errors, Ok-but-wrong views) and time of one run;
/// `world_from_part` are the views' true poses.
[[nodiscard]] RunScore run_score(const inspect::InspectionResult& r,
                                 const std::vector<Eigen::Isometry3d>& world_from_part);

/// Scores run.defects (found, centroid and peak errors; modulo the reference's symmetry when
/// views were posed up to it) and sets run.defective.false_defects.
void score_defects(const inspect::InspectionResult& r, PartRun& run);

/// Per-run details (JSON).
[[nodiscard]] nlohmann::json run_json(const PartRun& run);
/// Totals and error statistics over `runs` (JSON, units in the keys).
[[nodiscard]] nlohmann::json summary_json(const std::vector<const PartRun*>& runs);
/// A readable table of the summaries: one row per part plus "all" (textured) and "all plain",
/// then one row per defect type for each.
void print_table(std::ostream& out, const std::vector<PartRun>& runs);

}  // namespace inspect3d::cli::exp
