#include "flight/sil_plant.hpp"

#include <cmath>
#include <stdexcept>

#include "flight/airframe.hpp"
#include "flight/linear_helicopter.hpp"
#include "flight/rigid_body_helicopter.hpp"

namespace hfc::flight {

SilModelLoad load_sil_model(const std::string& path) {
  const AirframeLoad a = load_airframe(path);
  if (!a) return {{}, a.error};
  SilModel m;
  std::vector<SubsystemSignals> signals;
  for (const AirframeSubsystem& k : a->subsystems) {
    signals.push_back({&k.states, &k.inputs, &k.outputs, &k.disturbances});
    m.subsystems.push_back({k.A, k.B, k.E, k.C});
  }
  try {
    m.map = make_signal_map(signals, path);
  } catch (const std::invalid_argument& e) {
    return {{}, e.what()};
  }
  m.servo_limit_rad = a->servo_limit_rad;
  m.trim_phi_rad = a->trim_phi_rad, m.trim_theta_rad = a->trim_theta_rad;
  return {std::move(m), ""};
}

const char* to_string(PlantKind k) noexcept { return k == PlantKind::Linear ? "linear" : "nonlinear"; }

namespace {
// Whole integration steps of a delay, and the ring size that holds them (one entry per step at most, plus slack).
std::size_t delay_slots(double delay_s, double period_s) {
  return static_cast<std::size_t>(std::ceil(delay_s / period_s - 1e-9)) + 2;
}
}  // namespace

SilPlant::SilPlant(const SilModel& m, const SilOptions& o) : m_(m), o_(o), n_(m.map.states), rng_(o.seed) {
  role_of_state_.fill(-1);
  for (int r = 0; r < kRoleCount; ++r)
    if (m.map.state_of[static_cast<std::size_t>(r)] >= 0) role_of_state_[static_cast<std::size_t>(m.map.state_of[static_cast<std::size_t>(r)])] = static_cast<std::int8_t>(r);
  u_.setZero(m.map.inputs);
  commands_.assign(delay_slots(o.command_delay_s, o.integration_step_s), PendingCommand{0, u_});
  samples_.resize(delay_slots(o.sensor_delay_s, o.sensor_period_s));
}

void SilPlant::start() noexcept { sample(); }

void SilPlant::command(const ServoCommand& c) noexcept {
  InputVector u = InputVector::Zero(m_.map.inputs);
  if (c.u.size() == u.size())
    for (Eigen::Index i = 0; i < u.size(); ++i) {
      const double x = c.u(i);
      u(i) = std::isnan(x) ? 0.0 : std::fmax(-m_.servo_limit_rad, std::fmin(m_.servo_limit_rad, x));
    }
  if (o_.command_delay_s <= 0) {
    u_ = u;
    return;
  }
  // Queue it; a full line (commands faster than the integration step) replaces the newest entry.
  const std::size_t cap = commands_.size();
  if (command_count_ == cap) --command_count_;
  commands_[(command_head_ + command_count_) % cap] = {t_ + o_.command_delay_s, u};
  ++command_count_;
}

Eigen::Vector3d SilPlant::wind_at(double t) const noexcept {
  Eigen::Vector3d w = Eigen::Vector3d::Zero();
  for (const WindStep& s : o_.wind_steps)
    if (t >= s.time_s) w = s.wind_m_s;
  return w + turbulence_;
}

void SilPlant::disturbances(int k, const Eigen::Vector3d& wind_body, DisturbanceVector& w) const noexcept {
  const SignalMap::Subsystem& q = m_.map.subsystem[static_cast<std::size_t>(k)];
  w.setZero(q.disturbances);
  for (int j = 0; j < q.disturbances; ++j) {
    const int r = q.disturbance_role[static_cast<std::size_t>(j)];
    if (r == static_cast<int>(Role::wind_u)) w(j) = wind_body(0);
    else if (r == static_cast<int>(Role::wind_v)) w(j) = wind_body(1);
    else if (r == static_cast<int>(Role::wind_w)) w(j) = wind_body(2);
  }
}

void SilPlant::advance_to(double t_end) noexcept {
  const double h = o_.integration_step_s;
  const double a = std::exp(-h / o_.turbulence_time_constant_s), b = o_.turbulence_sigma_m_s * std::sqrt(1 - a * a);
  while (t_ + 0.5 * h <= t_end) {
    while (command_count_ > 0 && commands_[command_head_].at_s <= t_ + 1e-9) {
      u_ = commands_[command_head_].u;
      command_head_ = (command_head_ + 1) % commands_.size();
      --command_count_;
    }
    step(h, u_, wind_at(t_));  // wind held over the step
    t_ += h;
    if (o_.turbulence_sigma_m_s > 0)
      for (int i = 0; i < 3; ++i) turbulence_(i) = a * turbulence_(i) + b * normal_(rng_);
    if (t_ + 1e-9 >= next_sample_) sample();
  }
}

void SilPlant::sample() noexcept {
  observe(truth_);
  truth_.time_s = t_;
  const double a = std::exp(-o_.sensor_period_s / o_.gps_correlation_s), b = o_.gps_sigma_m * std::sqrt(1 - a * a);
  if (next_sample_ == 0) gps_error_ = o_.gps_sigma_m * normal_vector(normal_, rng_);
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

  // The sensor delay line: deliver the newest sample taken at least sensor_delay_s ago.
  const std::size_t cap = samples_.size();
  if (sample_count_ == cap) sample_head_ = (sample_head_ + 1) % cap, --sample_count_;
  samples_[(sample_head_ + sample_count_) % cap] = measured_;
  ++sample_count_;
  while (sample_count_ > 0 && samples_[sample_head_].time_s <= t_ - o_.sensor_delay_s + 1e-9) {
    delivered_ = samples_[sample_head_];
    sample_head_ = (sample_head_ + 1) % cap;
    --sample_count_;
  }
  if (t_ == 0 && delivered_.x.size() == 0) delivered_ = measured_;  // before the first delayed sample: the one at t = 0

  // Excursions of the truth.
  const SignalMap& s = m_.map;
  auto at = [&](Role r) { return s.state(r) >= 0 ? truth_.x(s.state(r)) : 0.0; };
  excursions_.max_tilt_rad = std::fmax(excursions_.max_tilt_rad, std::fmax(std::fabs(at(Role::phi)), std::fabs(at(Role::theta))));
  excursions_.max_body_speed_m_s = std::fmax(excursions_.max_body_speed_m_s, Eigen::Vector3d(at(Role::u), at(Role::v), at(Role::w)).norm());
  excursions_.max_rate_rad_s = std::fmax(excursions_.max_rate_rad_s, Eigen::Vector3d(at(Role::p), at(Role::q), at(Role::r)).norm());
  const double e = linearisation_error(u_, wind_at(t_));
  excursions_.max_linearisation_error = std::fmax(excursions_.max_linearisation_error, e);
  if (e > 0.1) {
    if (excursions_.first_linearisation_error_above_10pct_s < 0) excursions_.first_linearisation_error_above_10pct_s = t_;
    excursions_.time_linearisation_error_above_10pct_s += o_.sensor_period_s;
  }
  excursions_.thrust_limited_samples += thrust_limited();
}

const char* to_string(ModelPerturbation::Kind k) noexcept {
  return k == ModelPerturbation::Kind::Multiplicative ? "multiplicative" : k == ModelPerturbation::Kind::Additive ? "additive" : "none";
}

SilModel perturbed_model(const SilModel& m, const ModelPerturbation& p) {
  if (p.kind == ModelPerturbation::Kind::None) return m;
  if (!(p.bound >= 0) || p.bound > 1) throw std::invalid_argument("model_perturbation/bound: expected 0 to 1");
  SilModel out = m;
  std::mt19937_64 rng(p.seed);
  std::uniform_real_distribution<double> unit(-1.0, 1.0);
  const int iu = m.map.state(Role::u), iv = m.map.state(Role::v), iw = m.map.state(Role::w), iphi = m.map.state(Role::phi),
            itheta = m.map.state(Role::theta);
  const bool trimmed = m.trim_phi_rad != 0 || m.trim_theta_rad != 0;
  auto gravity_entry = [&](int gi, int gj) {
    if ((gi == iu && gj == itheta) || (gi == iv && gj == iphi)) return true;
    return trimmed && ((gi == iv && gj == itheta) || (gi == iw && (gj == iphi || gj == itheta)));
  };
  for (int k = 0; k < m.map.subsystems; ++k) {
    const int off = m.map.subsystem[static_cast<std::size_t>(k)].state_offset;
    SilModel::Subsystem& q = out.subsystems[static_cast<std::size_t>(k)];
    for (Eigen::MatrixXd* M : {&q.A, &q.B})
      for (Eigen::Index i = 0; i < M->rows(); ++i) {
        const int gi = off + static_cast<int>(i);
        if (gi == iphi || gi == itheta) continue;
        const double row = M->row(i).cwiseAbs().maxCoeff();
        for (Eigen::Index j = 0; j < M->cols(); ++j) {
          const double d = unit(rng);  // drawn for every entry, so the pattern does not depend on which are skipped
          const int gj = off + static_cast<int>(j);
          if (M == &q.A && gravity_entry(gi, gj)) continue;
          double& a = (*M)(i, j);
          if (p.kind == ModelPerturbation::Kind::Multiplicative) a *= 1 + d * p.bound;
          else a += d * p.bound * row;
        }
      }
  }
  return out;
}

std::unique_ptr<SilPlant> make_sil_plant(PlantKind kind, const SilModel& model, const RigidBody* body, const SilOptions& o) {
  const SilModel m = perturbed_model(model, o.model_perturbation);
  if (kind == PlantKind::Linear) return std::make_unique<LinearHelicopter>(m, o);
  if (!body) throw std::invalid_argument("the nonlinear plant needs the airframe's rigid body (rigid_body.json)");
  return std::make_unique<RigidBodyHelicopter>(m, *body, o);
}

}  // namespace hfc::flight
