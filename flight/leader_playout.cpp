#include "flight/leader_playout.hpp"

#include <cmath>
#include <stdexcept>
#include <string>

namespace hfc::flight {

LeaderPlayout::LeaderPlayout(double sensor_delay_s, double sample_period_s) {
  if (!std::isfinite(sensor_delay_s) || sensor_delay_s < 0)
    throw std::invalid_argument("leader playout: sensor_delay_s must be finite and >= 0 (s), got " + std::to_string(sensor_delay_s));
  if (!std::isfinite(sample_period_s) || !(sample_period_s > 0))
    throw std::invalid_argument("leader playout: sample_period_s must be finite and > 0 (s), got " + std::to_string(sample_period_s));
  period_s_ = sample_period_s;
  playout_s_ = sensor_delay_s + 2.5 * sample_period_s;
  // The states held newer than the cut: at most playout_s / period + 1 on the grid, and one flying.
  if (playout_s_ / period_s_ + 2 > static_cast<double>(kCapacity))
    throw std::invalid_argument("leader playout: a sensor delay of " + std::to_string(sensor_delay_s) + " s is more than " +
                                std::to_string(kCapacity - 4.5) + " sampling periods (" + std::to_string(sample_period_s) +
                                " s): the playout holds " + std::to_string(kCapacity) + " states");
}

void LeaderPlayout::push(const LeaderLink& accepted) noexcept {
  if (count_ == kCapacity) head_ = (head_ + 1) % kCapacity, --count_;
  held_[(head_ + count_) % kCapacity] = accepted;
  ++count_;
}

const LeaderLink& LeaderPlayout::at(double t) noexcept {
  const double cut = t - playout_s_;
  // The held states are in stamp order: take every one at or before the cut; the last taken flies.
  while (count_ > 0 && held_[head_].time_s <= cut) {
    flying_ = held_[head_];
    head_ = (head_ + 1) % kCapacity;
    --count_;
  }
  // Sampled every period, the leader has a state stamped within a period before the cut: an older one means it is missing.
  if (flying_.received && flying_.time_s < cut - period_s_) {
    if (late_ticks_++ == 0) first_late_s_ = t;
  }
  return flying_;
}

}  // namespace hfc::flight
