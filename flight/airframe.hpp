#pragma once
// The vehicle's own configuration: the airframe model it flies (the model
// file of data/<airframe>/model.json, read on the flight side), what each of
// its signals is called, in which unit, and what role the onboard stack reads
// it in. A gain set is flown only bound to it (bind_gain_set): the set must
// have been designed on this very model (its digest), with the same
// subsystems, dimensions, signal names, units and roles.
//
// Roles (docs/model-format.md): states u, v, w (body velocities, m/s), p, q, r
// (body rates, rad/s), phi, theta (Euler angles, rad), flap_a, flap_b (rotor
// flapping, rad); outputs u, v, w, r (what the outer loops control);
// disturbances wind_u, wind_v, wind_w (body-frame wind, m/s). A role fixes the
// unit: a signal whose unit differs from its role's is refused.
//
// Load time only (allocates, may take milliseconds).
#include <Eigen/Dense>
#include <string>
#include <vector>

#include "common/load_result.hpp"
#include "flight/gain_set.hpp"

namespace hfc::flight {

/// The unit a role is read in, or nullptr if `role` is not a known role.
const char* role_unit(const std::string& role) noexcept;
/// "" if the signal's role is empty or known and its unit is the role's;
/// otherwise why not (the gain-set and airframe loaders both ask).
std::string role_error(const NamedUnit& s);

struct AirframeSubsystem {
  std::string key;
  std::vector<NamedUnit> states, inputs, outputs, disturbances;
  Eigen::MatrixXd A, B, E, C;  ///< n x n, n x m, n x m_w, p x n: sizes checked against the signal lists
};

/// What this vehicle accepts beyond its model (the model file's
/// "onboard_limits", the operator's choice for the airframe; not part of the
/// model digest): judged against every gain set at load (judge_gain_set).
struct OnboardLimits {
  double outer_loop_time_constant_max_s = 0;  ///< the slowest outer-loop pole must be faster than -1 / this
  double outer_loop_gain_max_1_s = 0;         ///< every K_p entry at most this
  double formation_offset_min_m = 0, formation_offset_max_m = 0;  ///< |desired offset from the leader|
  double detection_delay_min_s = 0, detection_delay_max_s = 0;    ///< tau_d of Section 5.3.1
  double detection_band_max_m = 0;                                ///< the detector's hysteresis (docs/flight.md "Detector")
  double smoothing_min_s = 0, smoothing_max_s = 0;                ///< Delta t of Theorem 9
};

struct Airframe {
  std::string name;
  std::string model_file;
  /// Hex SHA-256 of the canonical JSON of what defines the model: servo limit,
  /// flight envelope (without its "source" text) and, per subsystem, signals
  /// and matrices (titles and provenance left out, so documentation edits
  /// do not orphan the gain sets designed on it).
  std::string model_digest;
  double servo_limit_rad = 0;
  /// The attitude the model is linearised at (the model file's optional
  /// "trim_attitude_rad" {phi, theta}, level if absent; in the digest when
  /// present): its phi and theta states are deviations from it, its tracked
  /// outputs are read there (check_airframe_fits_stack), and the nonlinear
  /// plant holds the body there.
  double trim_phi_rad = 0, trim_theta_rad = 0;
  FlightEnvelope envelope;
  OnboardLimits limits;
  std::vector<AirframeSubsystem> subsystems;  ///< in key order
  const AirframeSubsystem* subsystem(const std::string& key) const;
};

using AirframeLoad = common::LoadResult<Airframe>;
AirframeLoad load_airframe(const std::string& model_file);
AirframeLoad parse_airframe(std::string_view text, const std::string& source);

/// "" if the onboard stack can fly the airframe (the roles and sizes of
/// signal_map.hpp, and the tracked outputs what the outer loops read them as:
/// check_tracked_outputs_at_trim); otherwise what does not fit, naming the
/// file and signal.
std::string check_airframe_fits_stack(const Airframe& a);
/// "" if every output with role u, v or w is the velocity in the heading frame
/// (the ground frame turned by psi alone, as the stack's Omega(Theta) turns the
/// demand) and every output with role r the heading rate, each at the model's
/// trim attitude: the body velocities rotated through (phi0, theta0), and
/// psi' = (sin phi0 q + cos phi0 r) / cos theta0 (level: the body velocities
/// and r themselves). Entries within 1e-6 (the rows are dimensionless
/// kinematics of order 1; 1e-6 admits a published model's 7 significant digits,
/// while a 3-degree trim mistaken for level is off by sin 3 deg = 0.05).
/// Otherwise the first entry that differs, named by its C field.
std::string check_tracked_outputs_at_trim(const Airframe& a);

/// "" if every vehicle of `g` was designed on `a` and matches it signal for
/// signal; otherwise the first mismatch, naming the gain-set field
/// ("/content/vehicles/0/subsystems/1/states/2/unit: ...") and both values.
/// A set of schema hfc.gain_set/1 carries no model digest and is refused.
std::string bind_gain_set(const GainSet& g, const Airframe& a);

/// "" if every vehicle of `g` is one this vehicle may fly, judged against its
/// own configuration `a` rather than the set's word; else the first failure
/// naming the gain-set field and the limit. Recomputed here, outside the tick:
/// servo limit and envelope no wider than the airframe's; per subsystem
/// A + B F Hurwitz (eigenvalues) and G = -(C (A + B F)^-1 B)^-1 (relative 1e-6);
/// K_p positive and at most outer_loop_gain_max_1_s, the outer loop
/// [A + B F, -B G K_p; C, 0] Hurwitz with its slowest pole faster than
/// -1 / outer_loop_time_constant_max_s, and (unless kp_override) K_p inside the
/// ||G22|| box around k_p_nominal (small_gain_box.hpp); coordination speeds within
/// the envelope's velocity; for followers the formation's velocity bound within
/// the envelope, every vertex value within that bound and inside the
/// admissible set of its cell and label (Corollaries 2-3, Theorems 6-7,
/// recomputed on the partition; the set's stated margin no larger), the offset, tau_d and
/// Delta t within the limits; the validation list holding every check the
/// export always makes for this shape of set, each passed.
std::string judge_gain_set(const GainSet& g, const Airframe& a);

/// The checks a vehicle makes before it flies `g` with the airframe model in
/// `model_file`: the model loads, this stack can fly it, the set is bound to
/// it, and judge_gain_set accepts it. "" if all hold, else the first failure naming file and field.
std::string check_flight_binding(const GainSet& g, const std::string& model_file);

}  // namespace hfc::flight
