#pragma once
// Onboard: steps the discrete supervisor through its decision table. Real-time
// code: no allocation, no exceptions, bounded work per step (one table lookup);
// an event the supervisor does not expect in its state is a fault the caller
// sees, and the state does not change.
#include <cstddef>
#include <cstdint>
#include <span>

namespace hfc::flight {

enum class StepResult : std::uint8_t { Ok, UnexpectedEvent, BadEvent };

class SupervisorStepper {
 public:
  /// The table is borrowed (it lives in the loaded gain set): next[state * events + event], -1 = not expected.
  SupervisorStepper(std::span<const int> next, std::span<const int> command, int events, int initial_state) noexcept
      : next_(next), command_(command), events_(events), state_(initial_state) {}

  StepResult step(int event) noexcept {
    if (event < 0 || event >= events_) return StepResult::BadEvent;
    const int n = next_[static_cast<std::size_t>(state_) * static_cast<std::size_t>(events_) + static_cast<std::size_t>(event)];
    if (n < 0) return StepResult::UnexpectedEvent;
    state_ = n;
    return StepResult::Ok;
  }
  /// The command the supervisor issues in its current state, -1 if none.
  int command() const noexcept { return command_[static_cast<std::size_t>(state_)]; }
  int state() const noexcept { return state_; }

 private:
  std::span<const int> next_, command_;
  int events_;
  int state_;
};

}  // namespace hfc::flight
