#pragma once
// The nonlinear SIL plant: the helicopter as the 6-DOF rigid body of eqs.
// (2.1)-(2.5), with forces and moments from the identified model.
//
// Frames. The rigid body uses the thesis's frames: body x forward, y right,
// z down; ground north-east-down. The stack's conventions (vehicle_types.hpp)
// differ only in the vertical: the model's role w and the position's z are
// positive up, so w = -V_zb(down) and z = -z(down) at the boundary.
//
// Forces and moments (quasi-linear, docs/flight.md "Nonlinear plant"). The
// seed gives no nonlinear aerodynamics (the thesis's full model is in its
// reference [78]), so the aerodynamic specific force and angular acceleration
// are the identified model with the rigid-body part taken out:
//     f = (A - J_rb) x + B delta + E w_b,
// where J_rb is the Jacobian at the hover trim of what the rigid body
// contributes itself: gravity through B_b and the kinematics (2.3), both at the
// trim attitude (phi0, theta0) the model was linearised at (the model file's
// trim_attitude_rad; level by default, where they are -g theta in u', +g phi
// in v', phi' = p, theta' = q). The model's phi, theta are deviations from
// that trim. Then
//     V_b'  = -omega x V_b + B_b g + (f0_x + f_u, f0_y + f_v, -T),
//             T = f0_z + f_w (the rotor's specific thrust, clipped to
//             [0, T_max / m]),                                         (2.1)
// with f0 = g (sin theta0, -sin phi0 cos theta0, cos phi0 cos theta0) the
// rotor's specific force that holds the trim against gravity (level: 0, 0, g).
//     omega' = -J^-1 (omega x J omega) + (f_p, f_q, f_r),               (2.2)
//     attitude from omega (2.3), integrated as a unit quaternion,
//     P_g'  = B_b' V_b,                                                  (2.4)-(2.5)
// and every other state (flapping, the yaw gyro, any state without a rigid
// body role) follows its row of f, as in (2.6). By construction the Jacobian
// at hover is exactly (A, B); away from hover the rigid body's nonlinear terms
// (omega x V, the inertia coupling, gravity through large attitudes, the
// rotated kinematics) act, and couple the model's subsystems.
//
// Attitude: a unit quaternion (renormalised after every step), so no Euler
// singularity; phi, theta, psi are read from it (psi kept continuous, not
// wrapped, as on the linear plant). At |theta| = 90 deg phi and psi are not
// defined; the integration is unaffected.
//
// Servos: a first-order lag with a rate limit (rigid_body.json), after the
// clip to the servo limit (Remark 1) and the command delay.
//
// Cross-coupling beyond the rigid body's: none unless the scenario declares a
// bound (SilOptions::cross_coupling_bound); then f gains Delta x, Delta drawn
// once per scenario, only between states of different subsystems.
#include "flight/sil_plant.hpp"

namespace hfc::flight {

/// The plant's equations, a pure function of its state (testable alone).
class RigidBodyDynamics {
 public:
  /// Throws std::invalid_argument: a role the rigid body needs is missing
  /// (u, v, w, p, q, r, phi, theta), or the model's phi/theta rows are not the
  /// kinematics at the model's trim attitude (level: phi' = p, theta' = q) to
  /// 1e-6 of the model's largest entry (the attitude is integrated exactly).
  RigidBodyDynamics(const SilModel& m, const RigidBody& b, double cross_coupling_bound = 0, unsigned cross_coupling_seed = 1);

  static constexpr int kMaxZ = kMaxStates + 7 + kMaxInputs;
  using Z = Eigen::Matrix<double, Eigen::Dynamic, 1, 0, kMaxZ, 1>;  // [x (n), quaternion (4), position NED (3), servo (m)]
  int size() const noexcept { return n_ + 7 + m_; }

  /// The integrator state of a vehicle at rest in attitude (phi, theta, psi), position north-east-up.
  Z initial(const StateEstimate& at_rest) const noexcept;
  /// z' with the servo command u and the ground wind (north, east, up).
  void derivative(const Z& z, const InputVector& u, const Eigen::Vector3d& wind_neu, Z& dz) const noexcept;
  /// The state in the model's coordinates: x (phi, theta from the quaternion), position north-east-up, psi in (-pi, pi].
  void observe(const Z& z, StateEstimate& out) const noexcept;
  /// The plant's x' in the model's coordinates at model state x, heading psi,
  /// servo positions delta, ground wind: phi', theta' by (2.3). For the
  /// Jacobian check against (A, B) and for the linearisation error.
  StateVector model_derivative(const StateVector& x, double psi, const InputVector& delta, const Eigen::Vector3d& wind_neu) const noexcept;
  /// The linear model's x' = A x + B delta + E w_b, with the body wind by R(psi) as on the linear plant.
  StateVector linear_derivative(const StateVector& x, double psi, const InputVector& delta, const Eigen::Vector3d& wind_neu) const noexcept;
  /// The rotor's specific thrust at this state is at one of its limits.
  bool thrust_limited(const Z& z, const Eigen::Vector3d& wind_neu) const noexcept;
  const RigidBody& body() const noexcept { return b_; }
  /// The drawn cross-coupling (SilOptions::cross_coupling_bound), n x n; zero within each subsystem.
  const Eigen::MatrixXd& cross_coupling() const noexcept { return coupling_; }

 private:
  using Mat = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, 0, kMaxStates, kMaxStates>;
  using MatB = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, 0, kMaxStates, kMaxInputs>;
  using MatE = Eigen::Matrix<double, Eigen::Dynamic, 3, 0, kMaxStates, 3>;
  // The aerodynamic part f and the unclipped specific thrust at state z.
  void forces(const Z& z, const Eigen::Matrix3d& Bb, const Eigen::Vector3d& wind_neu, StateVector& f) const noexcept;

  RigidBody b_;
  double trim_phi_, trim_theta_;  // the model's trim attitude (SilModel)
  Eigen::Matrix3d J_inv_;
  int n_, m_;
  int iu_, iv_, iw_, ip_, iq_, ir_, iphi_, itheta_;
  double servo_limit_;
  Mat A_, L_;  // L = A - J_rb
  Eigen::Vector3d trim_force_;  // the rotor's specific force at the trim (x, y, thrust along -z; body, z down)
  MatB B_;
  MatE E_;  // per state, the coefficient of the body wind (wind_u, wind_v, wind_w up)
  Eigen::MatrixXd coupling_;
};

class RigidBodyHelicopter final : public SilPlant {
 public:
  RigidBodyHelicopter(const SilModel& m, const RigidBody& b, const SilOptions& o);
  PlantKind kind() const noexcept override { return PlantKind::Nonlinear; }
  const RigidBodyDynamics& dynamics() const noexcept { return d_; }

 private:
  void step(double h, const InputVector& u, const Eigen::Vector3d& wind) noexcept override;
  void observe(StateEstimate& truth) const noexcept override;
  double linearisation_error(const InputVector& u, const Eigen::Vector3d& wind) const noexcept override;
  bool thrust_limited() const noexcept override;

  RigidBodyDynamics d_;
  RigidBodyDynamics::Z z_;
  double psi_ = 0;  // continuous heading
  Eigen::Vector3d last_wind_ = Eigen::Vector3d::Zero();
};

}  // namespace hfc::flight
