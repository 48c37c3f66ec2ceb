#pragma once
// Onboard: steps the discrete supervisor through its decision table. Real-time
// code: no allocation, no exceptions, bounded work per step (one binary search
// over the current state's transitions); an event the supervisor does not
// expect in its state is a fault the caller sees, and the state does not change.
#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <span>

namespace hfc::flight {

enum class StepResult : std::uint8_t { Ok, UnexpectedEvent, BadEvent };

class SupervisorStepper {
 public:
  /// The table is borrowed (it lives in the loaded gain set), in compressed-row
  /// form: state x's transitions are edge_event/edge_next over [offset[x],
  /// offset[x+1]), sorted by event; command[x] is -1 where none is issued.
  SupervisorStepper(std::span<const int> offset, std::span<const int> edge_event, std::span<const int> edge_next,
                    std::span<const int> command, int events, int initial_state) noexcept
      : offset_(offset), edge_event_(edge_event), edge_next_(edge_next), command_(command), events_(events),
        state_(initial_state) {}

  StepResult step(int event) noexcept {
    if (event < 0 || event >= events_) return StepResult::BadEvent;
    const int to = next(event);
    if (to < 0) return StepResult::UnexpectedEvent;
    state_ = to;
    return StepResult::Ok;
  }
  /// The state `event` would lead to from the current one, -1 if it is not enabled there (nothing changes).
  int next(int event) const noexcept {
    if (event < 0 || event >= events_) return -1;
    const auto first = edge_event_.begin() + offset_[static_cast<std::size_t>(state_)];
    const auto last = edge_event_.begin() + offset_[static_cast<std::size_t>(state_) + 1];
    const auto it = std::lower_bound(first, last, event);
    return it == last || *it != event ? -1 : edge_next_[static_cast<std::size_t>(it - edge_event_.begin())];
  }
  /// The command the supervisor issues in its current state, -1 if none.
  int command() const noexcept { return command_[static_cast<std::size_t>(state_)]; }
  int state() const noexcept { return state_; }
  /// Restarts in `state` (e.g. the initial state of the cell the vehicle is in).
  void reset(int state) noexcept { state_ = state; }

 private:
  std::span<const int> offset_, edge_event_, edge_next_, command_;
  int events_;
  int state_;
};

}  // namespace hfc::flight
