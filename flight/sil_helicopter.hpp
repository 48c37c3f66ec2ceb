#pragma once
// Software-in-the-loop helicopter: the linearised model of the airframe (for
// the HeLion eq. (2.6) in its subsystems (2.10)-(2.11)), any subsystems the
// signal map can hold, with the heading rotation (2.8)-(2.9) and the position
// kinematics of (2.7) read through the roles u, v, w, r, servo saturation (Remark 1), wind (steps and a
// first-order Gauss-Markov turbulence per ground axis, the low-frequency form
// of the Dryden spectrum), and INS/GPS measurement errors at the sensor rate.
// Integrated with fixed-step RK4 finer than the control tick; every random
// draw comes from one seeded generator, so a run is reproducible bit for bit.
#include <Eigen/Dense>
#include <array>
#include <cstdint>
#include <random>
#include <string>
#include <vector>

#include "common/load_result.hpp"
#include "flight/vehicle_types.hpp"

namespace hfc::flight {

/// The plant, read from the model file (data/<airframe>/model.json) through
/// the vehicle's own airframe loader: per subsystem x' = A x + B u + E w, with
/// the disturbances taken by role (wind_u, wind_v, wind_w: body-frame wind).
struct SilModel {
  struct Subsystem {
    Eigen::MatrixXd A, B, E;
  };
  SignalMap map;  ///< with the disturbance roles
  std::vector<Subsystem> subsystems;
  double servo_limit_rad = 0.5;
};
using SilModelLoad = common::LoadResult<SilModel>;
/// The model file as a SIL plant; error names the file and what the stack cannot fly.
SilModelLoad load_sil_model(const std::string& path);

struct WindStep {
  double time_s = 0;
  Eigen::Vector3d wind_m_s = Eigen::Vector3d::Zero();  ///< ground frame (north, east, up), from this time on
};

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
  unsigned seed = 1;
};

class SilHelicopter {
 public:
  SilHelicopter(const SilModel& m, const SilOptions& o);

  /// Holds the servo command (clipped to the servo limit) until the next call;
  /// a command of the wrong size holds the servos at trim.
  void command(const ServoCommand& u) noexcept;
  /// Integrates to time t (in whole RK4 steps), sampling the sensors on their period.
  void advance_to(double t) noexcept;
  /// The latest sensor sample (time-stamped when it was taken).
  const StateEstimate& measurement() const noexcept { return measured_; }
  /// The true state, for judging a run.
  const StateEstimate& truth() const noexcept { return truth_; }
  double time() const noexcept { return t_; }

 private:
  using Vec = Eigen::Matrix<double, Eigen::Dynamic, 1, 0, kMaxStates + 4, 1>;  // [x (n), position (3), psi]
  Vec derivative(const Vec& z, const Eigen::Vector3d& wind) const noexcept;
  Eigen::Vector3d wind_at(double t) const noexcept;
  void sample() noexcept;

  SilModel m_;
  SilOptions o_;
  int n_;  // states
  std::array<std::int8_t, kMaxStates> role_of_state_{};  // Role, -1 if none (for the sensor noise)
  std::mt19937_64 rng_;
  std::normal_distribution<double> normal_{0.0, 1.0};
  Vec z_;
  InputVector u_;
  Eigen::Vector3d turbulence_ = Eigen::Vector3d::Zero(), gps_error_ = Eigen::Vector3d::Zero();
  double t_ = 0, next_sample_ = 0;
  StateEstimate truth_, measured_;
};

}  // namespace hfc::flight
