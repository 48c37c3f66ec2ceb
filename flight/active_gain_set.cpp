#include "flight/active_gain_set.hpp"

namespace hfc::flight {

ActiveGainSet::Offer ActiveGainSet::offer_file(const std::string& path, VehicleActivity now) {
  return offer(load_gain_set(path), now);
}

ActiveGainSet::Offer ActiveGainSet::offer(GainSetLoad load, VehicleActivity now) {
  if (load) {
    if (std::string e = check_gain_set_signature(*load, trust_); !e.empty()) {
      load.error = "gain set " + load->digest.substr(0, 16) + "... is not trusted: " + e;
      load.value.reset();
    } else if (std::string e = bind_gain_set(*load, airframe_); !e.empty()) {
      load.error = "gain set " + load->digest.substr(0, 16) + "... does not fit airframe " + airframe_.model_file + ": " + e;
      load.value.reset();
    }
  }
  if (!load) {
    last_refusal_ = load.error;
    return {Outcome::Refused, "refused, keeping " + (active_ ? "gain set " + active_->digest.substr(0, 12) : std::string("no gain set")) +
                                  ": " + load.error};
  }
  auto set = std::make_shared<const GainSet>(std::move(*load));
  if (now == VehicleActivity::FlyingMission) {
    pending_ = std::move(set);
    return {Outcome::Pending, "gain set " + pending_->digest.substr(0, 12) + " verified; applied when the mission ends (not mid-manoeuvre)"};
  }
  active_ = std::move(set);
  pending_.reset();
  return {Outcome::Applied, "gain set " + active_->digest.substr(0, 12) + " verified and active"};
}

bool ActiveGainSet::apply_pending(VehicleActivity now) {
  if (!pending_ || now == VehicleActivity::FlyingMission) return false;
  active_ = std::move(pending_);
  pending_.reset();
  return true;
}

}  // namespace hfc::flight
