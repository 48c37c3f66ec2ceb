#include "flight/realtime_setup.hpp"

#include <sched.h>
#include <sys/mman.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>

namespace hfc::flight {

namespace {

// Touches `bytes` of stack below this frame, so that the pages are mapped
// (and, with memory locked, resident) before the control loop runs.
__attribute__((noinline)) void prefault_stack(std::size_t bytes) {
  constexpr std::size_t kChunk = 4096;
  volatile unsigned char block[kChunk];
  block[0] = 0;
  if (bytes > kChunk) prefault_stack(bytes - kChunk);
  block[kChunk - 1] = block[0];
}

std::string system_error(int e) { return std::strerror(e); }

}  // namespace

std::optional<RealtimeOptions::Policy> policy_of(const std::string& name) {
  if (name == "fifo") return RealtimeOptions::Policy::Fifo;
  if (name == "rr") return RealtimeOptions::Policy::RoundRobin;
  if (name == "other") return RealtimeOptions::Policy::Other;
  return std::nullopt;
}

bool RealtimeReport::refused() const {
  if (!required) return false;
  for (const RealtimeStep& s : steps)
    if (!s.ok) return true;
  return false;
}

std::string RealtimeReport::text() const {
  std::string t;
  for (const RealtimeStep& s : steps)
    t += std::string(s.ok ? "ok: " : required ? "refused: " : "warning: ") + s.what + (s.detail.empty() ? "" : " (" + s.detail + ")") + "\n";
  return t;
}

RealtimeReport apply_realtime(const RealtimeOptions& o) {
  RealtimeReport r;
  r.required = o.required;
  if (o.cpu >= 0) {
    RealtimeStep s{"CPU affinity to CPU " + std::to_string(o.cpu), false, ""};
    if (o.cpu >= CPU_SETSIZE) {
      s.detail = "beyond this system's CPU set";
    } else {
      cpu_set_t set;
      CPU_ZERO(&set);
      CPU_SET(o.cpu, &set);
      s.ok = ::sched_setaffinity(0, sizeof set, &set) == 0;
      if (!s.ok) s.detail = system_error(errno);
    }
    r.steps.push_back(std::move(s));
  }
  if (o.policy != RealtimeOptions::Policy::Other) {
    const bool fifo = o.policy == RealtimeOptions::Policy::Fifo;
    RealtimeStep s{std::string("scheduling ") + (fifo ? "SCHED_FIFO" : "SCHED_RR") + " priority " + std::to_string(o.priority), false, ""};
    const int policy = fifo ? SCHED_FIFO : SCHED_RR;
    if (o.priority < ::sched_get_priority_min(policy) || o.priority > ::sched_get_priority_max(policy)) {
      s.detail = "priority outside " + std::to_string(::sched_get_priority_min(policy)) + ".." + std::to_string(::sched_get_priority_max(policy));
    } else {
      sched_param p{};
      p.sched_priority = o.priority;
      s.ok = ::sched_setscheduler(0, policy, &p) == 0;
      if (!s.ok) s.detail = system_error(errno);
    }
    r.steps.push_back(std::move(s));
  }
  if (o.lock_memory) {
    RealtimeStep s{"memory locked (mlockall current and future)", false, ""};
    s.ok = ::mlockall(MCL_CURRENT | MCL_FUTURE) == 0;
    if (!s.ok) s.detail = system_error(errno);
    r.steps.push_back(std::move(s));
  }
  if (o.prefault_stack_bytes > 0) {
    prefault_stack(o.prefault_stack_bytes);
    r.steps.push_back({"stack pre-faulted", true, std::to_string(o.prefault_stack_bytes) + " bytes"});
  }
  return r;
}

}  // namespace hfc::flight
