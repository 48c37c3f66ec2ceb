#pragma once
// The vehicle process's real-time set-up (docs/flight.md, "Real-time set-up"):
// scheduling policy and priority, memory locking, CPU affinity and a
// pre-faulted stack, applied once at start after everything is loaded and
// before the first tick. Each step is reported; a step that fails (no
// privilege, no such CPU) is a warning, or a refusal to fly where the options
// say the set-up is required. Load time only (allocates for the report).
#include <cstddef>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

namespace hfc::flight {

struct RealtimeOptions {
  enum class Policy : std::uint8_t { Other, Fifo, RoundRobin };
  Policy policy = Policy::Other;      ///< SCHED_OTHER (no change), SCHED_FIFO or SCHED_RR
  int priority = 0;                   ///< 1..99 for Fifo and RoundRobin
  bool lock_memory = false;           ///< mlockall(MCL_CURRENT | MCL_FUTURE): no page faults in the loop
  int cpu = -1;                       ///< pin the process to this CPU; -1: any
  std::size_t prefault_stack_bytes = 0;  ///< touch this much stack once, so the loop never faults it in
  bool required = false;              ///< a failed step refuses to fly instead of warning
};

/// "fifo", "rr" or "other"; std::nullopt for anything else.
std::optional<RealtimeOptions::Policy> policy_of(const std::string& name);

struct RealtimeStep {
  std::string what;    ///< e.g. "scheduling SCHED_FIFO priority 80"
  bool ok = false;
  std::string detail;  ///< why it failed (the system's message), or what was done
};

struct RealtimeReport {
  std::vector<RealtimeStep> steps;  ///< only the steps the options asked for
  bool required = false;
  /// A required set-up with a failed step: the process must not fly.
  bool refused() const;
  /// One line per step ("ok: ..." / "warning: ..." / "refused: ...").
  std::string text() const;
};

/// Applies every requested step to the calling process and reports each.
RealtimeReport apply_realtime(const RealtimeOptions& o);

}  // namespace hfc::flight
