#pragma once
// Every tick: the flight-envelope invariants Inv_R of Section 3.2.3 on the
// state estimate, and the health of the inputs (a stale or non-finite sensor
// reading, a lost ground-station link). Any of them is a Fault with its cause.
// Real-time: noexcept, no allocation.
#include <cstdint>

#include "flight/gain_set.hpp"
#include "flight/vehicle_types.hpp"

namespace hfc::flight {

enum class FaultCause : std::uint8_t {
  None, Altitude, Velocity, YawRate, Angle, NonFiniteSensor, StaleSensor, GroundLinkLost, LeaderLinkLost, External
};
const char* to_string(FaultCause c) noexcept;

struct MonitorOptions {
  double stale_after_s = 0.1;            ///< sensor older than this is stale (5 ticks at 50 Hz)
  double ground_link_timeout_s = 5.0;    ///< no ground-station message for this long
};

class EnvelopeMonitor {
 public:
  EnvelopeMonitor(const FlightEnvelope& e, const MonitorOptions& o) noexcept : e_(e), o_(o) {}
  /// The first violated condition at time `now`, or None.
  FaultCause check(const StateEstimate& x, double now, double last_ground_message_s) const noexcept;

 private:
  FlightEnvelope e_;
  MonitorOptions o_;
};

}  // namespace hfc::flight
