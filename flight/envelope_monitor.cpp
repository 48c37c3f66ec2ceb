#include "flight/envelope_monitor.hpp"

#include <bit>
#include <cmath>
#include <cstdint>

namespace hfc::flight {

const char* to_string(FaultCause c) noexcept {
  switch (c) {
    case FaultCause::None: return "none";
    case FaultCause::Altitude: return "altitude below the envelope (z > z_min)";
    case FaultCause::Velocity: return "body velocity beyond the envelope";
    case FaultCause::YawRate: return "yaw rate beyond the envelope";
    case FaultCause::Angle: return "attitude or flapping angle beyond the envelope";
    case FaultCause::NonFiniteSensor: return "non-finite sensor reading";
    case FaultCause::StaleSensor: return "stale sensor reading";
    case FaultCause::GroundLinkLost: return "ground-station link lost";
    case FaultCause::LeaderLinkLost: return "leader link lost beyond its timeout";
    case FaultCause::External: return "Fault event from the ground station";
    case FaultCause::SensorLayout: return "state estimate of the wrong size for the model";
    case FaultCause::HoldDrag: return "position hold reference dragged past the mission's limit";
  }
  return "?";
}

EnvelopeIndices::EnvelopeIndices(const SignalMap& m) noexcept {
  velocity = {m.state(Role::u), m.state(Role::v), m.state(Role::w)};
  yaw_rate = m.state(Role::r);
  for (Role r : {Role::phi, Role::theta, Role::flap_a, Role::flap_b})
    if (m.state(r) >= 0) angle[static_cast<std::size_t>(angles++)] = m.state(r);
}

FaultCause envelope_violation(const StateEstimate& x, const FlightEnvelope& e, const EnvelopeIndices& at) noexcept {
  if (!(x.position.z() > e.altitude_min_m)) return FaultCause::Altitude;
  const double* s = x.x.data();
  for (int i : at.velocity)
    if (std::abs(s[i]) >= e.velocity_max_m_s) return FaultCause::Velocity;
  if (std::abs(s[at.yaw_rate]) >= e.yaw_rate_max_rad_s) return FaultCause::YawRate;
  for (int k = 0; k < at.angles; ++k)
    if (std::abs(s[at.angle[static_cast<std::size_t>(k)]]) >= e.angle_max_rad) return FaultCause::Angle;
  return FaultCause::None;
}

// NaN or +-Inf anywhere: the exponent bits all set. Branch-free over the
// runtime length (Eigen's allFinite on the fixed-capacity vector was half of
// this check's time in the tick's profile).
namespace {
bool all_finite(const double* p, Eigen::Index n) noexcept {
  constexpr std::uint64_t kExponent = 0x7ff0000000000000ULL;
  std::uint64_t bad = 0;
  for (Eigen::Index i = 0; i < n; ++i) bad |= static_cast<std::uint64_t>((std::bit_cast<std::uint64_t>(p[i]) & kExponent) == kExponent);
  return bad == 0;
}
}  // namespace

FaultCause EnvelopeMonitor::check(const StateEstimate& x, double now, double last_ground) const noexcept {
  if (x.x.size() != states_) return FaultCause::SensorLayout;
  if (!all_finite(x.x.data(), x.x.size()) || !x.position.allFinite() || !std::isfinite(x.psi) || !std::isfinite(x.time_s))
    return FaultCause::NonFiniteSensor;
  if (now - x.time_s > o_.stale_after_s) return FaultCause::StaleSensor;
  if (now - last_ground > o_.ground_link_timeout_s) return FaultCause::GroundLinkLost;
  return envelope_violation(x, e_, at_);
}

}  // namespace hfc::flight
