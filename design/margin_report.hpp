#pragma once
// The design workflow of Chapter 2 and its stability-margin report: for each
// subsystem, the H-infinity inner loop (gamma iteration), the feedforward gain,
// the characteristic-loci k range, the ||G22|| tuning margin with K_p verdicts,
// and the time-domain checks of Section 2.4. JSON fields: docs/design-report.md.
#include <functional>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "analysis/characteristic_loci.hpp"
#include "analysis/gain_certificate.hpp"
#include "analysis/hinf_norm.hpp"
#include "analysis/stability_margins.hpp"
#include "analysis/time_response.hpp"
#include "analysis/tuning_margin.hpp"
#include "design/design_spec.hpp"
#include "design/plant_model.hpp"
#include "synthesis/hinf_state_feedback.hpp"

namespace hfc {

struct InnerLoopResponse {
  double settling_time_s = 0;     ///< of C x from x0 (no gust) into the band
  double gust_peak_output = 0;    ///< peak |C x| under the gust alone (m/s or rad/s)
  double gust_attenuation = 0;    ///< gust_peak_output / peak gust amplitude
  double open_loop_gust_peak = -1;///< the same without feedback; -1 if the open loop is unstable
  double peak_servo_rad = 0;      ///< peak |u| with x0 and the gust together
  bool within_servo_limit = false;
  Trajectory trace;               ///< x0 and the gust together: outputs [C x; u]
};

struct OuterLoopResponse {
  double settling_time_s = 0;     ///< last exit from the band around each reference channel
  double overshoot = 0;           ///< max over channels of max(y_i / r_i) - 1, >= 0
  Eigen::VectorXd final_output;
  double peak_servo_rad = 0;
  bool within_servo_limit = false;
  Trajectory trace;               ///< outputs [position/heading; u] for the reference step
};

/// One export gate of the spec (DesignGates) judged on the design.
struct GateResult {
  std::string gate;    ///< the spec field, e.g. "min_phase_margin_deg"
  std::string figure;  ///< what was measured, with where
  double value = 0, limit = 0;
  bool passed = false;
};

struct SubsystemReport {
  std::string key, title;
  RegularityCheck regularity;
  HinfDesign hinf;
  HurwitzCertificate inner_hurwitz;  ///< A + B F judged by eigenvalues and by Lyapunov
  HinfNorm closed_loop_tzw;       ///< ||T_hw||_inf of the closed inner loop, must not exceed gamma
  Eigen::MatrixXd G;              ///< feedforward gain
  NyquistGainRange k_range;       ///< K = k I on G_in
  TuningMargin margin;            ///< at k_p_nominal
  KpVerdict proposed;
  std::vector<KpVerdict> probes;
  InnerLoopResponse inner;
  OuterLoopResponse outer;
  /// With K_p closed: broken at the servo commands and at the outer-loop
  /// output (position / heading), loop-at-a-time and multiloop.
  BreakPointMargins margins_input, margins_output;
  double min_damping_ratio = 0;   ///< over the poles of the whole loop (K_p closed)
  std::vector<GateResult> gates;
  bool gates_passed() const;
  /// The numbers that guide the next try: gamma*, the k set, the margins.
  std::string guide() const;
};

struct MarginReport {
  std::string spec_file, model_file, model_name, workbench_commit;
  double servo_limit_rad = 0;
  std::vector<SubsystemReport> subsystems;
  nlohmann::json reference_comparison;  ///< null without a reference file
};

/// Runs the whole design. `progress` receives one line per step.
MarginReport run_design(const DesignSpec& spec, const PlantModel& model,
                        const std::function<void(const std::string&)>& progress = {});

nlohmann::json to_json(const MarginReport& report);
std::string to_text(const MarginReport& report);

}  // namespace hfc
