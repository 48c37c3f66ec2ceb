#pragma once
// Every tick: the flight-envelope invariants Inv_R of Section 3.2.3 on the
// state estimate, and the health of the inputs (a stale or non-finite sensor
// reading, a lost ground-station link). Any of them is a Fault with its cause.
// Real-time: noexcept, no allocation.
#include <array>
#include <cstdint>

#include "flight/gain_set.hpp"
#include "flight/vehicle_types.hpp"

namespace hfc::flight {

enum class FaultCause : std::uint8_t {
  None, Altitude, Velocity, YawRate, Angle, NonFiniteSensor, StaleSensor, GroundLinkLost, LeaderLinkLost, External,
  SensorLayout,  ///< the estimate does not have the model's number of states
  HoldDrag       ///< the position hold's reference dragged past the mission's hold_drag_limit_m (VehicleStack)
};
/// The last cause, for tables over every cause (telemetry codes, tests).
inline constexpr FaultCause kLastFaultCause = FaultCause::HoldDrag;
const char* to_string(FaultCause c) noexcept;

struct MonitorOptions {
  double stale_after_s = 0.1;            ///< sensor older than this is stale (5 ticks at 50 Hz)
  double ground_link_timeout_s = 5.0;    ///< no ground-station message for this long
};

/// Where Inv_R reads the state vector: the body velocities (u, v, w), the yaw
/// rate (r) and the angles (phi, theta and, where the model has them, flap_a,
/// flap_b), looked up by role once, at load.
struct EnvelopeIndices {
  explicit EnvelopeIndices(const SignalMap& m) noexcept;
  std::array<int, 3> velocity{};
  int yaw_rate = 0;
  std::array<int, 4> angle{};
  int angles = 0;  ///< how many of `angle` the model has
};

/// Inv_R of Section 3.2.3 on one state (altitude, velocity, yaw rate, angles),
/// or None. Precondition: x.x has the map's size.
FaultCause envelope_violation(const StateEstimate& x, const FlightEnvelope& e, const EnvelopeIndices& at) noexcept;
inline FaultCause envelope_violation(const StateEstimate& x, const FlightEnvelope& e, const SignalMap& m) noexcept {
  return envelope_violation(x, e, EnvelopeIndices(m));
}

class EnvelopeMonitor {
 public:
  /// Reads the body velocities (u, v, w), the yaw rate (r) and the angles
  /// (phi, theta and, where the model has them, flap_a, flap_b) by role.
  EnvelopeMonitor(const FlightEnvelope& e, const MonitorOptions& o, const SignalMap& m) noexcept : e_(e), o_(o), states_(m.states), at_(m) {}
  /// The first violated condition at time `now`, or None.
  FaultCause check(const StateEstimate& x, double now, double last_ground_message_s) const noexcept;

 private:
  FlightEnvelope e_;
  MonitorOptions o_;
  int states_;  ///< the model's number of states
  EnvelopeIndices at_;
};

}  // namespace hfc::flight
