#pragma once
// Which gain set a vehicle flies with. A refused file never replaces the active
// one (the vehicle keeps its last good set and says why), and a sound new set
// is applied only while the vehicle is not flying a mission: offered in flight,
// it waits until the vehicle is armed-but-idle (or disarmed) again. A set is
// sound when its signature is one the vehicle trusts (gain_set_signature.hpp),
// it binds to the vehicle's airframe and the vehicle's own configuration
// accepts it (bind_gain_set, judge_gain_set).
#include <memory>
#include <string>

#include "flight/airframe.hpp"
#include "flight/gain_set.hpp"
#include "flight/gain_set_signature.hpp"

namespace hfc::flight {

enum class VehicleActivity { Disarmed, ArmedIdle, FlyingMission };

class ActiveGainSet {
 public:
  enum class Outcome { Applied, Pending, Refused };
  struct Offer {
    Outcome outcome;
    std::string message;  ///< for the ground station / log
  };

  /// The vehicle's own airframe (every offered set is bound to it) and whose
  /// signatures it trusts. Precondition: check_airframe_fits_stack(airframe) is "".
  ActiveGainSet(Airframe airframe, GainSetTrust trust) : airframe_(std::move(airframe)), trust_(std::move(trust)) {}

  /// Loads, verifies, checks the signature, binds to the airframe and, if sound, applies (or queues) the file.
  Offer offer_file(const std::string& path, VehicleActivity now);
  Offer offer(GainSetLoad load, VehicleActivity now);
  /// Applies a queued set if `now` allows it; true if one was applied.
  bool apply_pending(VehicleActivity now);

  /// The set the vehicle flies with; nullptr before the first sound one.
  const GainSet* active() const { return active_.get(); }
  bool has_pending() const { return pending_ != nullptr; }
  const std::string& last_refusal() const { return last_refusal_; }

 private:
  Airframe airframe_;
  GainSetTrust trust_;
  std::shared_ptr<const GainSet> active_, pending_;
  std::string last_refusal_;
};

}  // namespace hfc::flight
