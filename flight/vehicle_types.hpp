#pragma once
// The signals the onboard stack exchanges, in the thesis's vocabulary
// (Sections 2.3, 3.2). Plain fixed-size data: the control tick never allocates.
//
// Frames: ground frame x north, y east, z up (altitude: the thesis's
// invariant is z > 0, and its outer loop integrates V_zb into z, so V_zb is
// taken positive up); heading psi about the vertical; body velocities are
// rotated by R(psi) of eq. (2.9).
#include <Eigen/Dense>
#include <cmath>
#include <cstdint>

#include "flight/signal_map.hpp"

namespace hfc::flight {

/// All subsystems' states (or inputs) concatenated in the order of the gain
/// set's subsystems; fixed capacity, sized at load: the tick never allocates.
using StateVector = Eigen::Matrix<double, Eigen::Dynamic, 1, 0, kMaxStates, 1>;
using InputVector = Eigen::Matrix<double, Eigen::Dynamic, 1, 0, kMaxInputs, 1>;

/// What the INS/GPS delivers to the stack.
struct StateEstimate {
  double time_s = 0;        ///< when it was measured
  StateVector x;            ///< the model's states (SignalMap says which is which)
  Eigen::Vector3d position = Eigen::Vector3d::Zero();  ///< ground frame, m
  double psi = 0;           ///< heading, rad
};

/// The ground-frame velocity from the body velocities, eq. (2.7)-(2.9).
/// Precondition: x has the map's size.
inline Eigen::Vector3d ground_velocity(const StateEstimate& e, const SignalMap& m) noexcept {
  const double c = std::cos(e.psi), s = std::sin(e.psi);
  const double u = e.x(m.state(Role::u)), v = e.x(m.state(Role::v));
  return {c * u - s * v, s * u + c * v, e.x(m.state(Role::w))};
}

/// The servo commands, all subsystems' inputs concatenated (HeLion: delta_col,
/// delta_pedal, delta_roll, delta_pitch), rad.
struct ServoCommand {
  InputVector u;
  bool saturated = false;  ///< some channel was clipped to the servo limit
  double peak() const { return u.size() ? u.cwiseAbs().maxCoeff() : 0.0; }
};

/// V_R of Section 3.2.3.
enum class RegulationMode : std::uint8_t { Start, VelocityControl, PositionControl };

/// What the coordination layer asks of the regulation layer (cmd_V / cmd_P and r).
struct RegulationCommand {
  RegulationMode mode = RegulationMode::Start;
  /// vc: [v_x, v_y (ground frame), v_z, omega_z]; pc: [x, y, z, psi] (m, rad).
  Eigen::Vector4d reference = Eigen::Vector4d::Zero();
  /// vc with position hold (CoordinationParameters::hold_axes): for each held
  /// axis the regulation layer adds pc's K_p (hold_reference - position) to
  /// the velocity demand (kHoldX | kHoldY | kHoldZ; ground frame, m); with
  /// kHoldHeading, pc's K_r wrap(hold_heading - psi) to the yaw-rate demand (rad).
  std::uint8_t hold_axes = 0;
  Eigen::Vector3d hold_reference = Eigen::Vector3d::Zero();
  double hold_heading = 0;
};

inline double wrap_angle(double a) {
  constexpr double kPi = 3.14159265358979323846;
  a = std::fmod(a + kPi, 2 * kPi);
  if (a < 0) a += 2 * kPi;
  return a - kPi;
}

}  // namespace hfc::flight
