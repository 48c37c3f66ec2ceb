#include "flight/sil_helicopter.hpp"

#include <cmath>

#include "flight/json.hpp"
#include "flight/read_file.hpp"

namespace hfc::flight {

namespace {

// Reads matrix `name` of subsystem `key` into m; returns an error text or "".
template <class M>
std::string read_matrix(const json::Value& subsystems, const char* key, const char* name, M& m) {
  const json::Value* s = subsystems.find(key);
  const json::Value* v = s ? s->find(name) : nullptr;
  const std::string at = std::string("/subsystems/") + key + "/" + name;
  if (!v || !v->is_array() || v->as_array().size() != static_cast<std::size_t>(m.rows())) return at + ": expected " + std::to_string(m.rows()) + " rows";
  for (Eigen::Index i = 0; i < m.rows(); ++i) {
    const json::Value& row = v->as_array()[static_cast<std::size_t>(i)];
    if (!row.is_array() || row.as_array().size() != static_cast<std::size_t>(m.cols()))
      return at + "/" + std::to_string(i) + ": expected " + std::to_string(m.cols()) + " columns";
    for (Eigen::Index j = 0; j < m.cols(); ++j) {
      const json::Value& x = row.as_array()[static_cast<std::size_t>(j)];
      if (!x.is_number()) return at + "/" + std::to_string(i) + "/" + std::to_string(j) + ": expected a number";
      m(i, j) = x.as_double();
    }
  }
  return "";
}

}  // namespace

SilModelLoad load_sil_model(const std::string& path) {
  SilModelLoad r;
  const auto bytes = read_file(path);
  if (!bytes) return {{}, path + ": cannot open the file"};
  const json::ParseResult p = json::parse(*bytes);
  if (!p.value) return {{}, path + ": not valid JSON: " + p.error};
  const json::Value* subs = p.value->find("subsystems");
  const json::Value* limit = p.value->find("servo_limit_rad");
  if (!subs) return {{}, path + ": missing field \"subsystems\""};
  if (!limit || !limit->is_number() || !(limit->as_double() > 0)) return {{}, path + ": /servo_limit_rad: expected a positive number"};
  r.model.servo_limit_rad = limit->as_double();
  for (const std::string& e : {read_matrix(*subs, "subsystem_1", "A", r.model.A1), read_matrix(*subs, "subsystem_1", "B", r.model.B1),
                               read_matrix(*subs, "subsystem_1", "E", r.model.E1), read_matrix(*subs, "subsystem_2", "A", r.model.A2),
                               read_matrix(*subs, "subsystem_2", "B", r.model.B2), read_matrix(*subs, "subsystem_2", "E", r.model.E2)})
    if (!e.empty()) return {{}, path + ": " + e};
  return r;
}

SilHelicopter::SilHelicopter(const SilModel& m, const SilOptions& o) : m_(m), o_(o), rng_(o.seed) {
  z_.segment<3>(11) = o.initial_position;
  z_(14) = o.initial_psi;
  sample();
}

void SilHelicopter::command(const ServoCommand& u) noexcept {
  u1_ = u.u1.cwiseMax(-m_.servo_limit_rad).cwiseMin(m_.servo_limit_rad);
  u2_ = u.u2.cwiseMax(-m_.servo_limit_rad).cwiseMin(m_.servo_limit_rad);
}

Eigen::Vector3d SilHelicopter::wind_at(double t) const noexcept {
  Eigen::Vector3d w = Eigen::Vector3d::Zero();
  for (const WindStep& s : o_.wind_steps)
    if (t >= s.time_s) w = s.wind_m_s;
  return w + turbulence_;
}

SilHelicopter::Vec SilHelicopter::derivative(const Vec& z, const Eigen::Vector3d& wind) const noexcept {
  Vec d;
  const double psi = z(14), c = std::cos(psi), s = std::sin(psi);
  // The model's disturbance inputs are body-frame wind: rotate the ground wind by R(psi).
  const Eigen::Vector2d wind_body(c * wind(0) + s * wind(1), -s * wind(0) + c * wind(1));
  d.segment<3>(0) = m_.A1 * z.segment<3>(0) + m_.B1 * u1_ + m_.E1 * wind(2);
  d.segment<8>(3) = m_.A2 * z.segment<8>(3) + m_.B2 * u2_ + m_.E2 * wind_body;
  const double vx = z(3), vy = z(4);
  d(11) = c * vx - s * vy;  // R(psi)' V_b, eq. (2.7)-(2.9)
  d(12) = s * vx + c * vy;
  d(13) = z(0);
  d(14) = z(1);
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
  truth_.x1 = z_.segment<3>(0);
  truth_.x2 = z_.segment<8>(3);
  truth_.position = z_.segment<3>(11);
  truth_.psi = z_(14);
  const double a = std::exp(-o_.sensor_period_s / o_.gps_correlation_s), b = o_.gps_sigma_m * std::sqrt(1 - a * a);
  if (next_sample_ == 0) gps_error_ = o_.gps_sigma_m * Eigen::Vector3d(normal_(rng_), normal_(rng_), normal_(rng_));
  else for (int i = 0; i < 3; ++i) gps_error_(i) = a * gps_error_(i) + b * normal_(rng_);
  measured_ = truth_;
  measured_.position += gps_error_;
  measured_.x1(0) += o_.velocity_noise_m_s * normal_(rng_);
  measured_.x1(1) += o_.rate_noise_rad_s * normal_(rng_);
  measured_.x2(0) += o_.velocity_noise_m_s * normal_(rng_);
  measured_.x2(1) += o_.velocity_noise_m_s * normal_(rng_);
  for (int i = 2; i < 4; ++i) measured_.x2(i) += o_.rate_noise_rad_s * normal_(rng_);
  for (int i = 4; i < 8; ++i) measured_.x2(i) += o_.angle_noise_rad * normal_(rng_);
  measured_.psi += o_.angle_noise_rad * normal_(rng_);
  next_sample_ = t_ + o_.sensor_period_s;
}

}  // namespace hfc::flight
