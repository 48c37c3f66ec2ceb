#pragma once
// The design spec: what the design command is asked to do for each subsystem.
// Format and field meanings: docs/design-spec-format.md.
#include <Eigen/Dense>
#include <string>
#include <vector>

#include "synthesis/hinf_state_feedback.hpp"

namespace hfc {

struct GustSpec {                 // a "1 - cos" gust on each disturbance channel
  Eigen::VectorXd amplitude;      ///< peak per disturbance channel (m/s)
  double start_s = 0, duration_s = 0;
};

struct SubsystemSpec {
  std::string key;
  Eigen::MatrixXd C12, D12;       ///< controlled output h = C12 x + D12 u
  GammaSearchOptions gamma_search;
  double k_p_nominal = 0;         ///< k_p of K_p = k_p I (Section 2.4.1.2)
  double k_max = 0;               ///< the largest k the Nyquist test checks
  Eigen::VectorXd K_p;            ///< the proposed decentralised gain diag(...)
  std::vector<Eigen::VectorXd> K_p_probes;  ///< further diagonals to judge (e.g. outside the box)
  Eigen::VectorXd x0;             ///< inner-loop response initial state
  GustSpec gust;
  double inner_duration_s = 0;
  Eigen::VectorXd reference_step; ///< outer-loop response target from 0
  double outer_duration_s = 0;
};

/// What a design must show before its gains are exported (hfc-design gains
/// export refuses, naming the gate and the figure). Defaults: the classical
/// aerospace 6 dB / 45 deg (MIL-F-9490D's for most modes), a disk margin of
/// 0.4 (balanced: +-3.5 dB and 22.6 deg for simultaneous gain and phase
/// change), 25 % overshoot, gusts attenuated (ratio below 1), closed-loop
/// damping at least 0.1, and settled before 80 % of the simulated time.
struct DesignGates {
  double min_disk_margin = 0.4;          ///< alpha, loop-at-a-time and multiloop, both break points
  double min_gain_margin_db = 6;         ///< both directions, loop-at-a-time, both break points
  double min_phase_margin_deg = 45;
  double max_overshoot = 0.25;           ///< fraction, outer-loop reference step
  double max_gust_attenuation = 1.0;     ///< inner loop: peak |C x| over peak gust, below this
  double min_damping_ratio = 0.1;        ///< every closed-loop pole (outer loop closed)
  double settled_within_fraction = 0.8;  ///< settling time below this fraction of the simulated time
};

/// Limits on a design spec, checked when it loads (docs/design-report.md "Spec limits").
inline constexpr double kMaxResponseDuration_s = 3600;
inline constexpr double kMaxSimulationSteps = 1e6;  ///< per response: duration / simulation_step_s

struct DesignSpec {
  std::string file, model_file, reference_file;  ///< paths resolved against the spec's folder
  double simulation_step_s = 0;
  double settling_band = 0;       ///< fraction of the step (or initial deviation)
  double disk_margin_skew = 0;    ///< sigma of the disk margins: 0 balanced, in (-1, 1)
  DesignGates gates;
  std::vector<SubsystemSpec> subsystems;
};

/// Reads a spec; sizes are checked against the model later (check_against_model).
DesignSpec load_design_spec(const std::string& file);

struct PlantModel;
/// Throws DesignError naming the spec field whose size does not fit the model.
void check_against_model(const DesignSpec& spec, const PlantModel& model);

}  // namespace hfc
