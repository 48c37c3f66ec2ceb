#pragma once
// The supervision layer H_S1 (Section 3.4): a timed mission automaton read
// from a mission file (docs/flight.md), driven by the external events
// StartMission and Fault. Before StartMission the vehicle is armed-but-idle
// (Start); then each task runs for its duration, or, for Ascend/Descend, until
// the coordination layer reports the height reached, or, for a Formation task
// "until ring_1", for its duration and then until the follower is in ring 1;
// the last task has no end.
// Fault, at any moment, leads to Emergency, which nothing leaves.
#include <string>
#include <vector>

#include "common/load_result.hpp"
#include "flight/coordination_layer.hpp"

namespace hfc::flight {

struct MissionTask {
  CoordinationMode mode = CoordinationMode::Hover;
  double duration_s = 0;  ///< 0: until done (Ascend/Descend) or for ever (the last task)
  double height_m = 0;    ///< Ascend / Descend
  double radius_m = 0;    ///< PathC: circle radius (0: the gain set's circle_radius)
  bool has_offset = false;  ///< Formation: fly at offset_m from the leader instead of the gain set's desired_offset
  Eigen::Vector3d offset_m = Eigen::Vector3d::Zero();  ///< ground frame (north, east, up)
  /// Formation ("until": "ring_1"): the task ends only once its duration has
  /// passed *and* the follower's estimate is in ring 1 of the task's slot (the
  /// cell the formation interface locates it in, as the run summary's
  /// "reached" judges). A reconfiguration certified for followers out of step
  /// flies its steps this way (docs/des.md "Reconfiguration").
  bool until_ring1 = false;
};

struct Mission {
  std::string name;
  std::vector<MissionTask> tasks;
  /// Optional (0: none): the farthest the position hold may drag its
  /// reference off the plan's track (CoordinationLayer::hold_drag_m, m) before
  /// the vehicle raises the fault HoldDrag. An obstacle certificate holds only
  /// while the leader's drag is within its tolerance (docs/des.md "Obstacles");
  /// `hfc-design ... --obstacles` writes the leader's mission with this set to
  /// it, so that losing the assumption is an emergency, not a silent flight on.
  double hold_drag_limit_m = 0;
};

using MissionLoad = common::LoadResult<Mission>;
MissionLoad load_mission(const std::string& path);
MissionLoad parse_mission(std::string_view text, const std::string& source);

class SupervisionLayer {
 public:
  enum class Phase : std::uint8_t { Idle, Flying, Finished, Emergency };
  static const char* to_string(Phase p) noexcept;
  /// Borrows the mission (it must outlive the layer).
  explicit SupervisionLayer(const Mission& m) noexcept : m_(&m) {}

  /// The external events; both take effect at the next step.
  void start_mission() noexcept { start_requested_ = true; }
  void fault() noexcept { fault_ = true; }

  /// One tick: returns true and sets `next` when the coordination layer must enter a new mode.
  /// `in_ring1`: the follower's estimate is in ring 1 of the running task's slot.
  bool step(double t, bool coordination_done, bool in_ring1, MissionTask& next) noexcept;

  Phase phase() const noexcept { return phase_; }
  int task() const noexcept { return task_; }  ///< index of the running task, -1 before the mission

 private:
  const Mission* m_;
  Phase phase_ = Phase::Idle;
  int task_ = -1;
  double task_start_ = 0;
  bool start_requested_ = false, fault_ = false;
};

}  // namespace hfc::flight
