#include "experiment.hpp"

namespace inspect3d::cli {

// Each experiment is defined in its own file (exp_<name>.cpp) and listed here.

// Structured-light accuracy (exp_plane_steps.cpp ... exp_coin.cpp, helpers in exp_common.hpp).
nlohmann::json run_plane_steps(const ExperimentOptions& o);
nlohmann::json run_noise_limit(const ExperimentOptions& o);
nlohmann::json run_sphere(const ExperimentOptions& o);
nlohmann::json run_bga(const ExperimentOptions& o);
nlohmann::json run_coin(const ExperimentOptions& o);
Experiment calibration_real_experiment();
nlohmann::json run_spu(const ExperimentOptions& o);            // exp_spu.cpp
Experiment statue_real_experiment();                           // exp_statue_real.cpp
Experiment slstudio_skull_experiment();                        // exp_slstudio_skull.cpp
nlohmann::json run_registration(const ExperimentOptions& o);   // exp_registration.cpp
nlohmann::json run_model360(const ExperimentOptions& o);       // exp_model360.cpp
nlohmann::json run_inspection(const ExperimentOptions& o);     // exp_inspection.cpp
nlohmann::json run_thermo_sim(const ExperimentOptions& o);     // exp_thermo_sim.cpp
nlohmann::json run_thermo_fusion(const ExperimentOptions& o);  // exp_thermo_fusion.cpp
nlohmann::json run_vdi2634(const ExperimentOptions& o);        // exp_vdi2634.cpp

std::vector<Experiment> all_experiments() {
  return {
      {"plane_steps", "Paper 003 Table I: 16 planes 0.1 mm apart, step error per family (um)",
       run_plane_steps},
      {"noise_limit", "Depth noise vs sqrt(2/N) sigma_I / B and vs the uncertainty field",
       run_noise_limit},
      {"sphere", "D150 mm sphere, rig scaled x6: fitted radius error and residual (um)",
       run_sphere},
      {"bga", "72 solder bumps (0.38-0.42 mm): heights above the local board plane", run_bga},
      {"coin", "Shiny coin: valid fraction and error inside/outside saturated areas", run_coin},
      calibration_real_experiment(),
      {"spu", "Stereo phase unwrapping + ADC (paper 000 sec. 2.1): correct fringe order, um",
       run_spu},
      statue_real_experiment(),
      slstudio_skull_experiment(),
      {"registration",
       "Neighbouring hand-turned views from random rotations and +-50 mm: success rate "
       "(< 0.05 deg, < 0.02 mm) and false trust, bunny and end cover, textured and plain",
       run_registration,
       {"bunny_textured", "bunny_plain", "end_cover_textured", "end_cover_plain"}},
      {"model360",
       "Hand-turned sequence around all sides -> 360-degree model vs the true mesh (mean, p95, "
       "max um) and keyframe pose errors, bunny and end cover",
       run_model360,
       {"bunny_textured", "end_cover_textured"}},
      {"inspection",
       "Whole inspection chain vs truth: seeded defects on end cover and bunny, hand-turned views; "
       "textured parts against a CAD library, plain ones against the CAD mesh (geometry only); "
       "found/false defects, centroid and peak errors, verdicts",
       run_inspection,
       {"end_cover_textured", "bunny_textured", "end_cover_plain", "bunny_plain"}},
      {"thermo_sim",
       "Simulated flash thermography of PMMA / CFRP / steel plates with flat-bottom holes: "
       "Parker accuracy, C1 of the blind-frequency depth fitted, depth error per depth, "
       "detection vs depth / diameter",
       run_thermo_sim},
      {"thermo_fusion",
       "IR thermograms registered onto height maps by two-ring fiducials (oblique 640 x 512 "
       "camera with a lens): registration rms, 3-D flaw position error, depth error per depth; "
       "two-stage + piecewise against the single projective",
       run_thermo_fusion},
      {"vdi2634",
       "VDI/VDE 2634-2 with the rig calibrated from simulated boards: P_F, P_S, SD, F (um), "
       "camera-projector and binocular, against the exact rig",
       run_vdi2634},
  };
}

}  // namespace inspect3d::cli
