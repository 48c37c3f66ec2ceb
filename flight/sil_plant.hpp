#pragma once
// What a software-in-the-loop run flies against: a plant (the helicopter's
// dynamics) inside its environment (wind steps and a first-order Gauss-Markov
// turbulence per ground axis, the low-frequency form of the Dryden spectrum;
// INS/GPS measurement errors at the sensor rate; transport delays on commands
// and on sensor data). Two plants share that environment:
//  - LinearHelicopter (linear_helicopter.hpp): the linearised model the
//    controllers were designed on, eq. (2.6)-(2.9);
//  - RigidBodyHelicopter (rigid_body_helicopter.hpp): the 6-DOF rigid body of
//    eqs. (2.1)-(2.5) with forces and moments from the identified model,
//    servos as flown and the rotor's thrust limit.
// Integrated with fixed-step RK4 finer than the control tick; every random
// draw comes from one seeded generator, in the same order for both plants, so
// a run is reproducible bit for bit and the two plants see the same noise.
#include <Eigen/Dense>
#include <array>
#include <cstdint>
#include <memory>
#include <random>
#include <string>
#include <vector>

#include "common/load_result.hpp"
#include "flight/rigid_body.hpp"
#include "flight/vehicle_types.hpp"

namespace hfc::flight {

/// The plant, read from the model file (data/<airframe>/model.json) through
/// the vehicle's own airframe loader: per subsystem x' = A x + B u + E w, with
/// the disturbances taken by role (wind_u, wind_v, wind_w: body-frame wind).
struct SilModel {
  struct Subsystem {
    Eigen::MatrixXd A, B, E;
    Eigen::MatrixXd C{};  ///< the tracked outputs (may be empty: the linear plant then reads the states by role)
  };
  SignalMap map;  ///< with the disturbance roles
  std::vector<Subsystem> subsystems;
  double servo_limit_rad = 0.5;
  double trim_phi_rad = 0, trim_theta_rad = 0;  ///< the model's trim attitude (airframe.hpp; level by default)
};
using SilModelLoad = common::LoadResult<SilModel>;
/// The model file as a SIL plant; error names the file and what the stack cannot fly.
SilModelLoad load_sil_model(const std::string& path);

struct WindStep {
  double time_s = 0;
  Eigen::Vector3d wind_m_s = Eigen::Vector3d::Zero();  ///< ground frame (north, east, up), from this time on
};

/// A declared uncertainty on the model's derivatives (campaigns; docs/flight.md
/// "Model perturbation"), drawn once from its own seed:
///  - Multiplicative: every nonzero A and B entry a becomes a (1 + d), d ~ U(-bound, bound);
///  - Additive: every A and B entry gets d * bound * max_k |row entry k of that matrix|.
/// Never on the phi/theta kinematic rows (they are not derivatives: phi' = p,
/// theta' = q) nor on the gravity entries, which the rigid body supplies
/// itself: u'-theta and v'-phi, and at a trim attitude that is not level also
/// v'-theta, w'-phi and w'-theta (level, gravity has no part in those three,
/// so a derivative there is aerodynamic and is perturbed).
struct ModelPerturbation {
  enum class Kind : std::uint8_t { None, Multiplicative, Additive };
  Kind kind = Kind::None;
  double bound = 0;  ///< [0, 1]
  unsigned seed = 1;
};
const char* to_string(ModelPerturbation::Kind k) noexcept;

/// Three standard normal draws as (x, y, z), drawn z first, then y, then x.
/// Sequenced on purpose: written as Vector3d(d(), d(), d()) the order is the
/// compiler's (GCC evaluates arguments right to left on x86-64 and left to
/// right on aarch64, so the two gave different flights for one seed); this
/// order is the one x86-64 builds always flew, so their logs are unchanged.
inline Eigen::Vector3d normal_vector(std::normal_distribution<double>& d, std::mt19937_64& rng) {
  const double z = d(rng), y = d(rng), x = d(rng);
  return {x, y, z};
}

/// The longest transport delay a scenario may set (commands or sensors), s.
inline constexpr double kMaxTransportDelay_s = 1.0;

struct SilOptions {
  double integration_step_s = 0.005;  ///< RK4 step (the control tick is 0.02 s)
  double sensor_period_s = 0.02;      ///< INS/GPS sample period
  Eigen::Vector3d initial_position = Eigen::Vector3d(0, 0, 10);
  double initial_psi = 0;
  std::vector<WindStep> wind_steps;
  double turbulence_sigma_m_s = 0;     ///< per axis; 0 = calm
  double turbulence_time_constant_s = 2.0;  ///< L/V of the Dryden form
  double gps_sigma_m = 3.0;            ///< 1 sigma per axis
  double gps_correlation_s = 60.0;     ///< GPS errors drift slowly (Gauss-Markov), they are not white
  double velocity_noise_m_s = 0.05, rate_noise_rad_s = 0.005, angle_noise_rad = 0.002;
  /// Transport delays, whole integration steps: a command acts this long after
  /// it is given; a measurement reaches the stack this long after it was
  /// taken (stamped with the time it was taken).
  double command_delay_s = 0, sensor_delay_s = 0;
  /// Nonlinear plant only: coupling between the model's subsystems beyond the
  /// rigid body's, as a declared bounded uncertainty (no coupled model of the
  /// airframe exists): every A entry linking states of different subsystems
  /// gets Delta_ij ~ U(-1, 1) * bound * max_k |A_ik|, drawn from its own seed.
  double cross_coupling_bound = 0;
  unsigned cross_coupling_seed = 1;
  ModelPerturbation model_perturbation;  ///< both plants
  unsigned seed = 1;
};

/// The largest excursions of the true state over a run, and where the linear
/// model stops describing the plant (docs/flight.md "Nonlinear plant").
struct PlantExcursions {
  double max_tilt_rad = 0;            ///< max(|phi|, |theta|)
  double max_body_speed_m_s = 0;      ///< |V_b|
  double max_rate_rad_s = 0;          ///< |omega_b|
  /// max over samples of |x'_plant - (A x + B delta + E w)| / max(|A x + B delta + E w|, 1):
  /// the part of the plant's derivative the linear model misses (0 on the linear plant).
  double max_linearisation_error = 0;
  double first_linearisation_error_above_10pct_s = -1;  ///< -1: never
  double time_linearisation_error_above_10pct_s = 0;
  long thrust_limited_samples = 0;    ///< samples at which the rotor thrust was at a limit
};

enum class PlantKind : std::uint8_t { Linear, Nonlinear };
const char* to_string(PlantKind k) noexcept;

class SilPlant {
 public:
  virtual ~SilPlant() = default;
  SilPlant(const SilPlant&) = delete;
  SilPlant& operator=(const SilPlant&) = delete;

  virtual PlantKind kind() const noexcept = 0;
  /// Holds the servo command (clipped to the servo limit; NaN held at trim)
  /// from now + command_delay_s until the next command acts; a command of the
  /// wrong size holds the servos at trim.
  void command(const ServoCommand& u) noexcept;
  /// Integrates to time t (in whole RK4 steps), sampling the sensors on their period.
  void advance_to(double t) noexcept;
  /// The latest sensor sample that has reached the stack (time-stamped when it was taken).
  const StateEstimate& measurement() const noexcept { return delivered_; }
  /// The true state now, for judging a run.
  const StateEstimate& truth() const noexcept { return truth_; }
  double time() const noexcept { return t_; }
  const PlantExcursions& excursions() const noexcept { return excursions_; }

 protected:
  SilPlant(const SilModel& m, const SilOptions& o);
  /// Call at the end of the derived constructor: the first sample.
  void start() noexcept;
  /// One RK4 step of length h with the servo command and the ground-frame wind held.
  virtual void step(double h, const InputVector& command, const Eigen::Vector3d& wind_ground) noexcept = 0;
  /// The true state in the model's coordinates (x, position north-east-up, psi).
  virtual void observe(StateEstimate& truth) const noexcept = 0;
  /// Linearisation error now (see PlantExcursions); thrust at a limit now.
  virtual double linearisation_error(const InputVector&, const Eigen::Vector3d&) const noexcept { return 0; }
  virtual bool thrust_limited() const noexcept { return false; }

  /// The body-frame wind by disturbance role, subsystem k's vector (model's w), from the ground wind in the body frame.
  using DisturbanceVector = Eigen::Matrix<double, Eigen::Dynamic, 1, 0, kMaxDisturbances, 1>;
  void disturbances(int k, const Eigen::Vector3d& wind_body_up, DisturbanceVector& w) const noexcept;

  SilModel m_;
  SilOptions o_;
  int n_;  // states

 private:
  Eigen::Vector3d wind_at(double t) const noexcept;
  void sample() noexcept;

  std::array<std::int8_t, kMaxStates> role_of_state_{};  // Role, -1 if none (for the sensor noise)
  std::mt19937_64 rng_;
  std::normal_distribution<double> normal_{0.0, 1.0};
  InputVector u_;  // the command acting now
  Eigen::Vector3d turbulence_ = Eigen::Vector3d::Zero(), gps_error_ = Eigen::Vector3d::Zero();
  double t_ = 0, next_sample_ = 0;
  StateEstimate truth_, measured_, delivered_;
  PlantExcursions excursions_;
  // Delay lines, sized at construction (nothing allocates while flying).
  struct PendingCommand {
    double at_s;
    InputVector u;
  };
  std::vector<PendingCommand> commands_;  // ring
  std::size_t command_head_ = 0, command_count_ = 0;
  std::vector<StateEstimate> samples_;    // ring
  std::size_t sample_head_ = 0, sample_count_ = 0;
};

/// The plant a scenario flies: linear (the design model) or nonlinear (needs
/// the airframe's rigid body). Throws std::invalid_argument naming what the
/// nonlinear plant cannot use in the model (a missing role, a kinematic row
/// that is not phi' = p, theta' = q). Applies o.model_perturbation.
/// `m` with the perturbation applied (`m` itself for Kind::None). Throws
/// std::invalid_argument for a bound outside [0, 1].
SilModel perturbed_model(const SilModel& m, const ModelPerturbation& p);

std::unique_ptr<SilPlant> make_sil_plant(PlantKind kind, const SilModel& m, const RigidBody* body, const SilOptions& o);

}  // namespace hfc::flight
