#pragma once
// One leader frame for every follower over UDP (docs/flight.md "Leader
// playout"). The followers' pair certificate (`hfc-design followers`,
// docs/des.md) reads every follower's cell against the same leader state: the
// leader's error and its motion are then common to two followers and cancel
// between them. The in-process executive broadcasts one state; over UDP each
// follower would hold its own newest message, and measured on the wedge (six
// processes) 18 % of the follower pairs' ticks flew against different states.
//
// So a follower flies, at tick t, the newest leader state stamped at or before
// t - playout_s, with playout_s the leader's sensor delay plus 2.5 sampling
// periods: a state so stamped was sent at least two periods before t (each
// follower has it unless a datagram is lost or more than two periods late),
// and the half period keeps the cut away from the stamps' grid (no two
// followers split a tie by rounding). A tick whose state is older than the
// playout wants (a newer state stamped before the cut exists but has not
// arrived) is counted late: the pair certificate does not cover it.
//
// Real-time: push() and at() are noexcept, allocate nothing and do bounded
// work (kCapacity); the constructor validates.
#include <array>
#include <cstddef>

#include "flight/formation_interface.hpp"

namespace hfc::flight {

class LeaderPlayout {
 public:
  static constexpr std::size_t kCapacity = 64;  ///< states held newer than the cut (the link's burst is 25)

  /// The playout for a leader whose states reach its own tick `sensor_delay_s`
  /// after they were measured, sampled every `sample_period_s`. Throws
  /// std::invalid_argument, naming the value, unless sensor_delay_s is finite
  /// and >= 0, sample_period_s finite and > 0, and playout_s / sample_period_s
  /// + 2 fits kCapacity.
  LeaderPlayout(double sensor_delay_s, double sample_period_s);

  double playout_s() const noexcept { return playout_s_; }
  /// A state take_leader_state accepted (so newer than every earlier one).
  /// When full, the oldest held state that is not yet flown is dropped.
  void push(const LeaderLink& accepted) noexcept;
  /// The state to fly at t: the newest pushed stamped at or before
  /// t - playout_s (t non-decreasing), the one flown before if none newer is, or
  /// a link not yet received. Counts the tick late when that state is more than
  /// a sampling period older than the cut.
  const LeaderLink& at(double t) noexcept;

  long late_ticks() const noexcept { return late_ticks_; }
  double first_late_s() const noexcept { return first_late_s_; }  ///< -1: none

 private:
  double playout_s_, period_s_;
  std::array<LeaderLink, kCapacity> held_{};  // a ring, oldest at head_, all newer than flying_
  std::size_t head_ = 0, count_ = 0;
  LeaderLink flying_;
  long late_ticks_ = 0;
  double first_late_s_ = -1;
};

}  // namespace hfc::flight
