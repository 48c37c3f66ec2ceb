#include "flight/rigid_body_helicopter.hpp"

#include <cmath>
#include <random>
#include <vector>
#include <stdexcept>
#include <string>

namespace hfc::flight {

namespace {

// Body -> NED rotation of the unit quaternion (w, x, y, z).
Eigen::Matrix3d rotation(double w, double x, double y, double z) noexcept {
  return Eigen::Quaterniond(w, x, y, z).toRotationMatrix();
}

// Euler angles (roll, pitch, yaw; the 3-2-1 sequence of eq. (2.5)) of a body -> NED rotation.
Eigen::Vector3d euler(const Eigen::Matrix3d& R) noexcept {
  const double s = std::fmax(-1.0, std::fmin(1.0, -R(2, 0)));
  return {std::atan2(R(2, 1), R(2, 2)), std::asin(s), std::atan2(R(1, 0), R(0, 0))};
}

Eigen::Vector4d quaternion(double phi, double theta, double psi) noexcept {
  const double cr = std::cos(phi / 2), sr = std::sin(phi / 2), cp = std::cos(theta / 2), sp = std::sin(theta / 2),
               cy = std::cos(psi / 2), sy = std::sin(psi / 2);
  return {cr * cp * cy + sr * sp * sy, sr * cp * cy - cr * sp * sy, cr * sp * cy + sr * cp * sy, cr * cp * sy - sr * sp * cy};
}

double wrap(double a) noexcept { return std::remainder(a, 2 * 3.14159265358979323846); }

}  // namespace

RigidBodyDynamics::RigidBodyDynamics(const SilModel& m, const RigidBody& b, double cross_coupling_bound, unsigned cross_coupling_seed)
    : b_(b), trim_phi_(m.trim_phi_rad), trim_theta_(m.trim_theta_rad), J_inv_(b.inertia_kg_m2.inverse()), n_(m.map.states), m_(m.map.inputs), servo_limit_(m.servo_limit_rad) {
  if (const std::string e = check_rigid_body(b); !e.empty()) throw std::invalid_argument(b.file + ": " + e);
  auto need = [&](Role r) {
    const int i = m.map.state(r);
    if (i < 0) throw std::invalid_argument(std::string("the nonlinear plant needs a state with role \"") + role_name(r) + "\" (a rigid body has it)");
    return i;
  };
  iu_ = need(Role::u), iv_ = need(Role::v), iw_ = need(Role::w), ip_ = need(Role::p), iq_ = need(Role::q), ir_ = need(Role::r);
  iphi_ = need(Role::phi), itheta_ = need(Role::theta);
  A_.setZero(n_, n_);
  B_.setZero(n_, m_);
  E_.setZero(n_, 3);
  for (int k = 0; k < m.map.subsystems; ++k) {
    const SignalMap::Subsystem& q = m.map.subsystem[static_cast<std::size_t>(k)];
    const SilModel::Subsystem& p = m.subsystems[static_cast<std::size_t>(k)];
    A_.block(q.state_offset, q.state_offset, q.states, q.states) = p.A;
    B_.block(q.state_offset, q.input_offset, q.states, q.inputs) = p.B;
    for (int j = 0; j < q.disturbances; ++j) {
      const int r = q.disturbance_role[static_cast<std::size_t>(j)];
      const int col = r == static_cast<int>(Role::wind_u) ? 0 : r == static_cast<int>(Role::wind_v) ? 1 : r == static_cast<int>(Role::wind_w) ? 2 : -1;
      if (col >= 0) E_.block(q.state_offset, col, q.states, 1) += p.E.col(j);
    }
  }
  // The declared cross-coupling: only between subsystems, never on the kinematic rows.
  coupling_ = Eigen::MatrixXd::Zero(n_, n_);
  if (!(cross_coupling_bound >= 0) || !std::isfinite(cross_coupling_bound))
    throw std::invalid_argument("cross_coupling_bound: must be zero or positive");
  if (cross_coupling_bound > 0) {
    std::mt19937_64 rng(cross_coupling_seed);
    std::uniform_real_distribution<double> unit(-1.0, 1.0);
    std::vector<int> subsystem_of(static_cast<std::size_t>(n_));
    for (int k = 0; k < m.map.subsystems; ++k)
      for (int i = 0; i < m.map.subsystem[static_cast<std::size_t>(k)].states; ++i)
        subsystem_of[static_cast<std::size_t>(m.map.subsystem[static_cast<std::size_t>(k)].state_offset + i)] = k;
    for (int i = 0; i < n_; ++i) {
      if (i == iphi_ || i == itheta_) continue;
      const double row = A_.row(i).cwiseAbs().maxCoeff();
      for (int j = 0; j < n_; ++j)
        if (subsystem_of[static_cast<std::size_t>(i)] != subsystem_of[static_cast<std::size_t>(j)])
          coupling_(i, j) = unit(rng) * cross_coupling_bound * row;
    }
  }
  // J_rb: what the rigid body itself contributes at the hover trim (gravity
  // through B_b, the kinematics (2.3)), at the trim attitude (phi0, theta0):
  // gravity's body components g (-s_theta, s_phi c_theta, c_phi c_theta) (z
  // down) differentiated there, in the model's rows (w up); level, only
  // -g theta in u' and +g phi in v' remain.
  L_ = A_ + coupling_;
  const double g = b.gravity_m_s2, sf = std::sin(trim_phi_), cf = std::cos(trim_phi_), st = std::sin(trim_theta_),
               ct = std::cos(trim_theta_);
  L_(iu_, itheta_) += g * ct;
  L_(iv_, iphi_) -= g * cf * ct;
  L_(iv_, itheta_) += g * sf * st;
  L_(iw_, iphi_) -= g * sf * ct;
  L_(iw_, itheta_) -= g * cf * st;
  L_(iphi_, ip_) -= 1;
  L_(iphi_, iq_) -= sf * st / ct;
  L_(iphi_, ir_) -= cf * st / ct;
  L_(itheta_, iq_) -= cf;
  L_(itheta_, ir_) += sf;
  // The rotor's specific force at the trim holds the body there against gravity.
  trim_force_ = Eigen::Vector3d(g * st, -g * sf * ct, g * cf * ct);
  // 1e-6: a published model's kinematic rows carry 7 or 8 significant digits
  // (data/lynx: cos^2 + sin^2 of its trim roll is 1 - 5e-7); the rows are not
  // integrated (the attitude is exact), so such a residual changes nothing flown.
  const double scale = std::fmax(1.0, A_.cwiseAbs().maxCoeff());
  for (const auto& [row, name] : {std::pair{iphi_, "phi"}, std::pair{itheta_, "theta"}}) {
    const double resid = std::fmax(L_.row(row).cwiseAbs().maxCoeff(),
                                   std::fmax(m_ ? B_.row(row).cwiseAbs().maxCoeff() : 0.0, E_.row(row).cwiseAbs().maxCoeff()));
    if (resid > 1e-6 * scale)
      throw std::invalid_argument(std::string("the nonlinear plant integrates the attitude exactly (eq. 2.3): the model's ") + name +
                                  " row must be the hover kinematics " + name + "' = " + (row == iphi_ ? "p" : "q") +
                                  " at the model's trim attitude (its trim_attitude_rad, level if absent)" +
                                  " with no input or wind term (largest other entry " + std::to_string(resid) + ")");
  }
}

RigidBodyDynamics::Z RigidBodyDynamics::initial(const StateEstimate& s) const noexcept {
  Z z = Z::Zero(size());
  const double phi = (s.x.size() == n_ ? s.x(iphi_) : 0.0) + trim_phi_, theta = (s.x.size() == n_ ? s.x(itheta_) : 0.0) + trim_theta_;
  if (s.x.size() == n_) z.head(n_) = s.x;
  z.segment<4>(n_) = quaternion(phi, theta, s.psi);
  z.segment<3>(n_ + 4) = Eigen::Vector3d(s.position(0), s.position(1), -s.position(2));
  return z;
}

void RigidBodyDynamics::forces(const Z& z, const Eigen::Matrix3d& Bb, const Eigen::Vector3d& wind_neu, StateVector& f) const noexcept {
  const Eigen::Vector3d wb = Bb * Eigen::Vector3d(wind_neu(0), wind_neu(1), -wind_neu(2));  // body frame, z down
  const Eigen::Vector3d w_model(wb(0), wb(1), -wb(2));                                        // the model's roles: w up
  const Eigen::Vector3d e = euler(Bb.transpose());
  StateVector x = z.head(n_);
  x(iphi_) = e(0) - trim_phi_;
  x(itheta_) = e(1) - trim_theta_;
  f.noalias() = L_ * x;
  if (m_) {
    const auto servo = z.segment(n_ + 7, m_);
    f.noalias() += B_ * servo;
  }
  f.noalias() += E_ * w_model;
}

void RigidBodyDynamics::derivative(const Z& z, const InputVector& u, const Eigen::Vector3d& wind_neu, Z& dz) const noexcept {
  dz.setZero(size());
  const double qw = z(n_), qx = z(n_ + 1), qy = z(n_ + 2), qz = z(n_ + 3);
  const Eigen::Matrix3d R = rotation(qw, qx, qy, qz), Bb = R.transpose();
  StateVector f(n_);
  forces(z, Bb, wind_neu, f);
  const double g = b_.gravity_m_s2;
  const Eigen::Vector3d V(z(iu_), z(iv_), -z(iw_)), w(z(ip_), z(iq_), z(ir_));
  const double thrust = std::fmax(0.0, std::fmin(b_.rotor_thrust_max_n / b_.mass_kg, trim_force_(2) + f(iw_)));
  const Eigen::Vector3d Vd =
      -w.cross(V) + Bb.col(2) * g + Eigen::Vector3d(trim_force_(0) + f(iu_), trim_force_(1) + f(iv_), -thrust);  // (2.1)
  const Eigen::Vector3d wd = -J_inv_ * w.cross(b_.inertia_kg_m2 * w) + Eigen::Vector3d(f(ip_), f(iq_), f(ir_));  // (2.2)
  dz.head(n_) = f.head(n_);  // the states without a rigid-body role follow the identified model, as in (2.6)
  dz(iu_) = Vd(0), dz(iv_) = Vd(1), dz(iw_) = -Vd(2);
  dz(ip_) = wd(0), dz(iq_) = wd(1), dz(ir_) = wd(2);
  dz(iphi_) = 0, dz(itheta_) = 0;  // the attitude lives in the quaternion
  // (2.3) as a quaternion: q' = q (x) (0, omega) / 2.
  dz(n_) = 0.5 * (-qx * w(0) - qy * w(1) - qz * w(2));
  dz(n_ + 1) = 0.5 * (qw * w(0) + qy * w(2) - qz * w(1));
  dz(n_ + 2) = 0.5 * (qw * w(1) - qx * w(2) + qz * w(0));
  dz(n_ + 3) = 0.5 * (qw * w(2) + qx * w(1) - qy * w(0));
  dz.segment<3>(n_ + 4) = R * V;  // (2.4): P_g' = B_b' V_b
  if (m_ && b_.servo_time_constant_s > 0)
    for (int i = 0; i < m_; ++i) {
      double rate = (u(i) - z(n_ + 7 + i)) / b_.servo_time_constant_s;
      if (b_.servo_rate_limit_rad_s > 0) rate = std::fmax(-b_.servo_rate_limit_rad_s, std::fmin(b_.servo_rate_limit_rad_s, rate));
      dz(n_ + 7 + i) = rate;
    }
}

bool RigidBodyDynamics::thrust_limited(const Z& z, const Eigen::Vector3d& wind_neu) const noexcept {
  const Eigen::Matrix3d Bb = rotation(z(n_), z(n_ + 1), z(n_ + 2), z(n_ + 3)).transpose();
  StateVector f(n_);
  forces(z, Bb, wind_neu, f);
  const double t = trim_force_(2) + f(iw_);
  return t <= 0 || t >= b_.rotor_thrust_max_n / b_.mass_kg;
}

void RigidBodyDynamics::observe(const Z& z, StateEstimate& out) const noexcept {
  const Eigen::Matrix3d R = rotation(z(n_), z(n_ + 1), z(n_ + 2), z(n_ + 3));
  const Eigen::Vector3d e = euler(R);
  out.x = z.head(n_);
  out.x(iphi_) = e(0) - trim_phi_;
  out.x(itheta_) = e(1) - trim_theta_;
  const Eigen::Vector3d p = z.segment<3>(n_ + 4);
  out.position = Eigen::Vector3d(p(0), p(1), -p(2));
  out.psi = e(2);
}

StateVector RigidBodyDynamics::model_derivative(const StateVector& x, double psi, const InputVector& delta,
                                                const Eigen::Vector3d& wind_neu) const noexcept {
  StateEstimate s;
  s.x = x;
  s.psi = psi;
  Z z = initial(s);
  if (m_) z.segment(n_ + 7, m_) = delta;
  Z dz;
  derivative(z, delta, wind_neu, dz);
  StateVector out = dz.head(n_);
  const double phi = x(iphi_) + trim_phi_, theta = x(itheta_) + trim_theta_, p = x(ip_), q = x(iq_), r = x(ir_);
  out(iphi_) = p + std::tan(theta) * (q * std::sin(phi) + r * std::cos(phi));  // (2.3)
  out(itheta_) = q * std::cos(phi) - r * std::sin(phi);
  return out;
}

StateVector RigidBodyDynamics::linear_derivative(const StateVector& x, double psi, const InputVector& delta,
                                                 const Eigen::Vector3d& wind_neu) const noexcept {
  const double c = std::cos(psi), s = std::sin(psi);
  const Eigen::Vector3d wind_body(c * wind_neu(0) + s * wind_neu(1), -s * wind_neu(0) + c * wind_neu(1), wind_neu(2));
  StateVector d = A_ * x;
  if (m_) d.noalias() += B_ * delta;
  d.noalias() += E_ * wind_body;
  return d;
}

RigidBodyHelicopter::RigidBodyHelicopter(const SilModel& m, const RigidBody& b, const SilOptions& o)
    : SilPlant(m, o), d_(m, b, o.cross_coupling_bound, o.cross_coupling_seed) {
  StateEstimate rest;
  rest.x = StateVector::Zero(n_);
  rest.position = o.initial_position;
  rest.psi = o.initial_psi;
  z_ = d_.initial(rest);
  psi_ = o.initial_psi;
  start();
}

void RigidBodyHelicopter::step(double h, const InputVector& u, const Eigen::Vector3d& w) noexcept {
  last_wind_ = w;
  const int m = m_.map.inputs;
  if (m && d_.body().servo_time_constant_s == 0) z_.segment(n_ + 7, m) = u;  // ideal servos follow the command at once
  RigidBodyDynamics::Z k1, k2, k3, k4, y;
  d_.derivative(z_, u, w, k1);
  y = z_ + 0.5 * h * k1;
  d_.derivative(y, u, w, k2);
  y = z_ + 0.5 * h * k2;
  d_.derivative(y, u, w, k3);
  y = z_ + h * k3;
  d_.derivative(y, u, w, k4);
  z_ += h / 6 * (k1 + 2 * k2 + 2 * k3 + k4);
  z_.segment<4>(n_).normalize();
  StateEstimate now;
  d_.observe(z_, now);
  psi_ += wrap(now.psi - psi_);
}

void RigidBodyHelicopter::observe(StateEstimate& truth) const noexcept {
  d_.observe(z_, truth);
  truth.psi = psi_;
}

double RigidBodyHelicopter::linearisation_error(const InputVector&, const Eigen::Vector3d& wind) const noexcept {
  StateEstimate s;
  d_.observe(z_, s);
  const int m = m_.map.inputs;
  const InputVector delta = m ? InputVector(z_.segment(n_ + 7, m)) : InputVector();
  const StateVector lin = d_.linear_derivative(s.x, s.psi, delta, wind);
  const StateVector nl = d_.model_derivative(s.x, s.psi, delta, wind);
  return (nl - lin).norm() / std::fmax(lin.norm(), 1.0);
}

bool RigidBodyHelicopter::thrust_limited() const noexcept { return d_.thrust_limited(z_, last_wind_); }

}  // namespace hfc::flight
