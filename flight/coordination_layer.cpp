#include "flight/coordination_layer.hpp"

#include <algorithm>
#include <cmath>

namespace hfc::flight {

const char* to_string(CoordinationMode m) noexcept {
  switch (m) {
    case CoordinationMode::Start: return "Start";
    case CoordinationMode::PathZ: return "PathZ";
    case CoordinationMode::PathC: return "PathC";
    case CoordinationMode::Ascend: return "Ascend";
    case CoordinationMode::Hover: return "Hover";
    case CoordinationMode::Vel: return "Vel";
    case CoordinationMode::Descend: return "Descend";
    case CoordinationMode::Emergency: return "Emergency";
    case CoordinationMode::FormationVel: return "Formation";
  }
  return "?";
}

bool emergency_holds_position(FaultCause cause) noexcept {
  switch (cause) {
    case FaultCause::GroundLinkLost:
    case FaultCause::LeaderLinkLost:
    case FaultCause::External:
    case FaultCause::HoldDrag: return true;
    case FaultCause::None:
    case FaultCause::Altitude:
    case FaultCause::Velocity:
    case FaultCause::YawRate:
    case FaultCause::Angle:
    case FaultCause::NonFiniteSensor:
    case FaultCause::StaleSensor:
    case FaultCause::SensorLayout: return false;
  }
  return false;
}

void CoordinationLayer::enter(CoordinationMode mode, const StateEstimate& x, double height_m, double radius_m, FaultCause cause) noexcept {
  mode_ = mode;
  emergency_hold_ = mode == CoordinationMode::Emergency && p_.hold_axes && emergency_holds_position(cause);
  entry_ = x.position;
  entry_psi_ = x.psi;
  entry_t_ = x.time_s;
  height_ = height_m;
  radius_ = radius_m > 0 ? radius_m : p_.circle_radius_m;
  hold_reference_ = x.position;  // hold_drag_ runs on: the restart's own offset is within the band, counted per entry by an obstacle certificate
  hold_heading_ = x.psi;
  hold_t_ = x.time_s;
  entered_ = true;
  done_ = false;
}

RegulationCommand CoordinationLayer::step(const StateEstimate& x, double t, const Eigen::Vector3d& formation_velocity, double formation_height) noexcept {
  RegulationCommand c;
  if (!entered_) enter(mode_, x);
  const double tau = std::max(0.0, t - entry_t_);
  auto position = [&](const Eigen::Vector3d& p) {
    c.mode = RegulationMode::PositionControl;
    c.reference << p, entry_psi_;
  };
  auto velocity = [&](const Eigen::Vector3d& v, double height) {
    c.mode = RegulationMode::VelocityControl;
    c.reference << v, 0;
    if (p_.hold_axes) {
      hold_reference_ += v * std::max(0.0, t - hold_t_);  // the yaw rate commanded here is 0: the heading reference stays
      hold_t_ = t;
      if (std::isfinite(height)) hold_reference_.z() = height;  // a 2-D follower: its leader's height + the offset
      const double band = mode_ == CoordinationMode::Emergency && p_.emergency_hold_band_m > 0 ? p_.emergency_hold_band_m : p_.hold_band_m;
      const Eigen::Vector2d before = hold_reference_.head<2>();
      for (int a = 0; a < 3; ++a)  // anti-windup; a NaN position passes through (the monitor faults on it)
        hold_reference_(a) = std::clamp(hold_reference_(a), x.position(a) - band, x.position(a) + band);
      const Eigen::Vector2d drag = hold_reference_.head<2>() - before;
      if (drag.allFinite()) {  // a NaN position is not counted: the monitor faults on it
        hold_drag_ += drag;
        hold_drag_m_ = std::max(hold_drag_m_, hold_drag_.norm());
      }
      // Within the band of the heading, the short way round (a NaN heading passes through: the monitor faults on it).
      if (p_.hold_axes & kHoldHeading)
        hold_heading_ = x.psi + std::clamp(wrap_angle(hold_heading_ - x.psi), -p_.hold_heading_band_rad, p_.hold_heading_band_rad);
      c.hold_axes = p_.hold_axes;
      c.hold_reference = hold_reference_;
      c.hold_heading = hold_heading_;
    }
  };
  switch (mode_) {
    case CoordinationMode::Start:
      c.mode = RegulationMode::Start;
      break;
    case CoordinationMode::Hover:
      position(entry_);
      break;
    case CoordinationMode::Ascend:
    case CoordinationMode::Descend: {
      const double rate = mode_ == CoordinationMode::Ascend ? p_.ascend_rate_m_s : -p_.descend_rate_m_s;
      const double target = entry_.z() + (mode_ == CoordinationMode::Ascend ? height_ : -height_);
      const double z = std::abs(rate * tau) >= height_ ? target : entry_.z() + rate * tau;
      position({entry_.x(), entry_.y(), z});
      done_ = z == target && std::abs(x.position.z() - target) < p_.position_capture_m;
      break;
    }
    case CoordinationMode::PathZ: {
      // Legs of zigzag_leg north, alternating zigzag_width east and back, at zigzag_speed.
      const double L = std::hypot(p_.zigzag_leg_m, p_.zigzag_width_m);
      const double s = p_.zigzag_speed_m_s * tau;
      const double k = std::floor(s / L), f = s / L - k;
      const bool odd = std::fmod(k, 2.0) != 0;
      const double east = p_.zigzag_width_m * (odd ? 1 - f : f);
      position(entry_ + Eigen::Vector3d((k + f) * p_.zigzag_leg_m, east, 0));
      break;
    }
    case CoordinationMode::PathC: {
      // The circle through the entry point with its centre circle_radius east of it, flown at circle_speed.
      const double R = radius_, a = -1.5707963267948966 - p_.circle_speed_m_s * tau / R;
      position(entry_ + Eigen::Vector3d(R * std::cos(a), R + R * std::sin(a), 0));
      break;
    }
    case CoordinationMode::Vel:
      velocity(p_.velocity_command_m_s, std::numeric_limits<double>::quiet_NaN());
      break;
    case CoordinationMode::Emergency:
      if (emergency_hold_) {
        velocity(Eigen::Vector3d::Zero(), std::numeric_limits<double>::quiet_NaN());  // held at the entry position
        break;
      }
      c.mode = RegulationMode::VelocityControl;  // stop where it is: zero velocity, zero yaw rate
      c.reference.setZero();
      break;
    case CoordinationMode::FormationVel:
      velocity(formation_velocity, formation_height);
      break;
  }
  last_ = c;
  return c;
}

}  // namespace hfc::flight
