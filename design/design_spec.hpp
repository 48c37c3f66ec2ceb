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

struct DesignSpec {
  std::string file, model_file, reference_file;  ///< paths resolved against the spec's folder
  double simulation_step_s = 0;
  double settling_band = 0;       ///< fraction of the step (or initial deviation)
  std::vector<SubsystemSpec> subsystems;
};

/// Reads a spec; sizes are checked against the model later (check_against_model).
DesignSpec load_design_spec(const std::string& file);

struct PlantModel;
/// Throws DesignError naming the spec field whose size does not fit the model.
void check_against_model(const DesignSpec& spec, const PlantModel& model);

}  // namespace hfc
