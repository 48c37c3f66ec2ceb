#include "flight/linear_helicopter.hpp"

#include <cmath>

namespace hfc::flight {

LinearHelicopter::LinearHelicopter(const SilModel& m, const SilOptions& o) : SilPlant(m, o) {
  z_.setZero(n_ + 4);
  z_.segment<3>(n_) = o.initial_position;
  z_(n_ + 3) = o.initial_psi;
  start();
}

LinearHelicopter::Vec LinearHelicopter::derivative(const Vec& z, const InputVector& u, const Eigen::Vector3d& wind) const noexcept {
  Vec d(n_ + 4);
  const double psi = z(n_ + 3), c = std::cos(psi), s = std::sin(psi);
  // The model's disturbance inputs are body-frame wind: rotate the ground wind by R(psi), eq. (2.9).
  const Eigen::Vector3d wind_body(c * wind(0) + s * wind(1), -s * wind(0) + c * wind(1), wind(2));
  DisturbanceVector w;
  for (int k = 0; k < m_.map.subsystems; ++k) {
    const SignalMap::Subsystem& q = m_.map.subsystem[static_cast<std::size_t>(k)];
    const SilModel::Subsystem& p = m_.subsystems[static_cast<std::size_t>(k)];
    disturbances(k, wind_body, w);
    auto dx = d.segment(q.state_offset, q.states);
    dx.noalias() = p.A * z.segment(q.state_offset, q.states);
    dx.noalias() += p.B * u.segment(q.input_offset, q.inputs);
    if (q.disturbances > 0) dx.noalias() += p.E * w;
  }
  const double vx = z(m_.map.state(Role::u)), vy = z(m_.map.state(Role::v));
  d(n_) = c * vx - s * vy;  // R(psi)' V_b, eq. (2.7)-(2.9)
  d(n_ + 1) = s * vx + c * vy;
  d(n_ + 2) = z(m_.map.state(Role::w));
  d(n_ + 3) = z(m_.map.state(Role::r));
  return d;
}

void LinearHelicopter::step(double h, const InputVector& u, const Eigen::Vector3d& w) noexcept {
  const Vec k1 = derivative(z_, u, w), k2 = derivative(z_ + 0.5 * h * k1, u, w), k3 = derivative(z_ + 0.5 * h * k2, u, w),
            k4 = derivative(z_ + h * k3, u, w);
  z_ += h / 6 * (k1 + 2 * k2 + 2 * k3 + k4);
}

void LinearHelicopter::observe(StateEstimate& truth) const noexcept {
  truth.x = z_.head(n_);
  truth.position = z_.segment<3>(n_);
  truth.psi = z_(n_ + 3);
}

}  // namespace hfc::flight
