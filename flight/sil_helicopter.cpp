#include "flight/sil_helicopter.hpp"

#include <cmath>
#include <stdexcept>

#include "flight/airframe.hpp"

namespace hfc::flight {

SilModelLoad load_sil_model(const std::string& path) {
  const AirframeLoad a = load_airframe(path);
  if (!a) return {{}, a.error};
  SilModel m;
  std::vector<SubsystemSignals> signals;
  for (const AirframeSubsystem& k : a->subsystems) {
    signals.push_back({&k.states, &k.inputs, &k.outputs, &k.disturbances});
    m.subsystems.push_back({k.A, k.B, k.E});
  }
  try {
    m.map = make_signal_map(signals, path);
  } catch (const std::invalid_argument& e) {
    return {{}, e.what()};
  }
  m.servo_limit_rad = a->servo_limit_rad;
  return {std::move(m), ""};
}

SilHelicopter::SilHelicopter(const SilModel& m, const SilOptions& o) : m_(m), o_(o), n_(m.map.states), rng_(o.seed) {
  role_of_state_.fill(-1);
  for (int r = 0; r < kRoleCount; ++r)
    if (m.map.state_of[static_cast<std::size_t>(r)] >= 0) role_of_state_[static_cast<std::size_t>(m.map.state_of[static_cast<std::size_t>(r)])] = static_cast<std::int8_t>(r);
  z_.setZero(n_ + 4);
  z_.segment<3>(n_) = o.initial_position;
  z_(n_ + 3) = o.initial_psi;
  u_.setZero(m.map.inputs);
  sample();
}

void SilHelicopter::command(const ServoCommand& u) noexcept {
  if (u.u.size() != u_.size()) {
    u_.setZero();
    return;
  }
  u_ = u.u.cwiseMax(-m_.servo_limit_rad).cwiseMin(m_.servo_limit_rad);
}

Eigen::Vector3d SilHelicopter::wind_at(double t) const noexcept {
  Eigen::Vector3d w = Eigen::Vector3d::Zero();
  for (const WindStep& s : o_.wind_steps)
    if (t >= s.time_s) w = s.wind_m_s;
  return w + turbulence_;
}

SilHelicopter::Vec SilHelicopter::derivative(const Vec& z, const Eigen::Vector3d& wind) const noexcept {
  Vec d(n_ + 4);
  const double psi = z(n_ + 3), c = std::cos(psi), s = std::sin(psi);
  // The model's disturbance inputs are body-frame wind: rotate the ground wind by R(psi).
  std::array<double, kRoleCount> by_role{};
  by_role[static_cast<std::size_t>(Role::wind_u)] = c * wind(0) + s * wind(1);
  by_role[static_cast<std::size_t>(Role::wind_v)] = -s * wind(0) + c * wind(1);
  by_role[static_cast<std::size_t>(Role::wind_w)] = wind(2);
  for (int k = 0; k < m_.map.subsystems; ++k) {
    const SignalMap::Subsystem& q = m_.map.subsystem[static_cast<std::size_t>(k)];
    const SilModel::Subsystem& p = m_.subsystems[static_cast<std::size_t>(k)];
    Eigen::Matrix<double, Eigen::Dynamic, 1, 0, kMaxDisturbances, 1> w(q.disturbances);
    for (int j = 0; j < q.disturbances; ++j) {
      const int r = q.disturbance_role[static_cast<std::size_t>(j)];
      w(j) = r < 0 ? 0.0 : by_role[static_cast<std::size_t>(r)];
    }
    auto dx = d.segment(q.state_offset, q.states);
    dx.noalias() = p.A * z.segment(q.state_offset, q.states);
    dx.noalias() += p.B * u_.segment(q.input_offset, q.inputs);
    if (q.disturbances > 0) dx.noalias() += p.E * w;
  }
  const double vx = z(m_.map.state(Role::u)), vy = z(m_.map.state(Role::v));
  d(n_) = c * vx - s * vy;  // R(psi)' V_b, eq. (2.7)-(2.9)
  d(n_ + 1) = s * vx + c * vy;
  d(n_ + 2) = z(m_.map.state(Role::w));
  d(n_ + 3) = z(m_.map.state(Role::r));
  return d;
}

void SilHelicopter::advance_to(double t_end) noexcept {
  const double h = o_.integration_step_s;
  const double a = std::exp(-h / o_.turbulence_time_constant_s), b = o_.turbulence_sigma_m_s * std::sqrt(1 - a * a);
  while (t_ + 0.5 * h <= t_end) {
    const Eigen::Vector3d w = wind_at(t_);  // held over the step
    const Vec k1 = derivative(z_, w), k2 = derivative(z_ + 0.5 * h * k1, w), k3 = derivative(z_ + 0.5 * h * k2, w),
              k4 = derivative(z_ + h * k3, w);
    z_ += h / 6 * (k1 + 2 * k2 + 2 * k3 + k4);
    t_ += h;
    if (o_.turbulence_sigma_m_s > 0)
      for (int i = 0; i < 3; ++i) turbulence_(i) = a * turbulence_(i) + b * normal_(rng_);
    if (t_ + 1e-9 >= next_sample_) sample();
  }
}

void SilHelicopter::sample() noexcept {
  truth_.time_s = t_;
  truth_.x = z_.head(n_);
  truth_.position = z_.segment<3>(n_);
  truth_.psi = z_(n_ + 3);
  const double a = std::exp(-o_.sensor_period_s / o_.gps_correlation_s), b = o_.gps_sigma_m * std::sqrt(1 - a * a);
  if (next_sample_ == 0) gps_error_ = o_.gps_sigma_m * Eigen::Vector3d(normal_(rng_), normal_(rng_), normal_(rng_));
  else for (int i = 0; i < 3; ++i) gps_error_(i) = a * gps_error_(i) + b * normal_(rng_);
  measured_ = truth_;
  measured_.position += gps_error_;
  // INS noise by role, in state order (a state without a role is measured as it is).
  for (int i = 0; i < n_; ++i) {
    const int r = role_of_state_[static_cast<std::size_t>(i)];
    if (r < 0) continue;
    const Role role = static_cast<Role>(r);
    const double sigma = role <= Role::w ? o_.velocity_noise_m_s : role <= Role::r ? o_.rate_noise_rad_s : o_.angle_noise_rad;
    measured_.x(i) += sigma * normal_(rng_);
  }
  measured_.psi += o_.angle_noise_rad * normal_(rng_);
  next_sample_ = t_ + o_.sensor_period_s;
}

}  // namespace hfc::flight
