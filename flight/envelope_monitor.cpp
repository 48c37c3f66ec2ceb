#include "flight/envelope_monitor.hpp"

#include <cmath>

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
  }
  return "?";
}

FaultCause EnvelopeMonitor::check(const StateEstimate& x, double now, double last_ground) const noexcept {
  if (!x.x1.allFinite() || !x.x2.allFinite() || !x.position.allFinite() || !std::isfinite(x.psi) || !std::isfinite(x.time_s))
    return FaultCause::NonFiniteSensor;
  if (now - x.time_s > o_.stale_after_s) return FaultCause::StaleSensor;
  if (now - last_ground > o_.ground_link_timeout_s) return FaultCause::GroundLinkLost;
  if (!(x.position.z() > e_.altitude_min_m)) return FaultCause::Altitude;
  if (std::abs(x.x2(0)) >= e_.velocity_max_m_s || std::abs(x.x2(1)) >= e_.velocity_max_m_s || std::abs(x.x1(0)) >= e_.velocity_max_m_s)
    return FaultCause::Velocity;
  if (std::abs(x.x1(1)) >= e_.yaw_rate_max_rad_s) return FaultCause::YawRate;
  for (int i = 4; i < 8; ++i)  // phi, theta, a_s, b_s
    if (std::abs(x.x2(i)) >= e_.angle_max_rad) return FaultCause::Angle;
  return FaultCause::None;
}

}  // namespace hfc::flight
