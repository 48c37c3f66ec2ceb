#pragma once
// One vehicle's onboard stack: supervision H_S1, coordination H_P1,
// regulation H_R and, for a follower, the formation interface layer H_F,
// composed per Definitions 1-2 (composability is checked when the stack is
// built), with the envelope monitor raising Fault. tick() is the control tick:
// noexcept, no allocation, bounded work, deterministic for the same inputs.
#include <optional>
#include <string>
#include <vector>

#include "flight/coordination_layer.hpp"
#include "flight/envelope_monitor.hpp"
#include "flight/formation_interface.hpp"
#include "flight/gain_set.hpp"
#include "flight/hybrid_automaton.hpp"
#include "flight/mission.hpp"
#include "flight/regulation_layer.hpp"

namespace hfc::flight {

struct StackOptions {
  MonitorOptions monitor;
  FormationOptions formation;
  /// Slower layers at their own rates: the supervision layer steps every
  /// `supervision_every` control ticks, the coordination layer's reference
  /// generators every `coordination_every` (held in between). A Fault is
  /// handled at the tick it is raised whatever the rates.
  int supervision_every = 1, coordination_every = 1;
};

struct TickInput {
  double t = 0;
  StateEstimate estimate;
  bool start_mission = false, fault = false;  ///< ground-station events received since the last tick
  double last_ground_message_s = 0;
  LeaderLink leader;                          ///< followers
};

struct TickOutput {
  ServoCommand servo;
  RegulationCommand regulation;
  CoordinationMode coordination = CoordinationMode::Start;
  SupervisionLayer::Phase phase = SupervisionLayer::Phase::Idle;
  int task = -1;
  FaultCause fault = FaultCause::None;  ///< the latched first fault
  bool formation_active = false;
  FormationInterface::Output formation;
  double hold_drag_m = 0;  ///< CoordinationLayer::hold_drag_m after this tick
  /// The velocity the vehicle sends with its state to the followers that fly
  /// relative to it. In formation its commanded velocity (its reference's
  /// plus its field), so that a chain's followers feed forward commands
  /// rather than every velocity loop's error ahead of them (measured in the
  /// wind: 17 of 40 campaign samples with a body-velocity fault feeding
  /// forward the measured velocity, none with the command; docs/campaign.md
  /// "A chain"), passed through a first-order lag of time constant Delta t,
  /// the gain set's smoothing time of Theorem 9 (VehicleStack::broadcast_lag_s),
  /// started at the measured velocity when the formation starts: the steps of
  /// a command (the formation's start, a cut blend, the reference's own) would
  /// otherwise add up along a chain (peak servo 0.09, 0.18, 0.27, 0.33 rad four
  /// deep), as the field's own switches would without Theorem 9's blend. A lag
  /// as long as the velocity loop's own (its mean delay, 1.15 s for the HeLion)
  /// lets a follower fall behind its reference's moves (measured,
  /// docs/campaign.md "A chain"). Otherwise (the leader, as in the thesis) its
  /// estimated ground velocity.
  Eigen::Vector3d broadcast_velocity = Eigen::Vector3d::Zero();
};

class VehicleStack {
 public:
  /// Throws std::invalid_argument naming the problem (no such vehicle in the
  /// set, a follower's mission without a formation, a hold drag limit without
  /// a horizontal position hold, layers not composable).
  VehicleStack(const GainSet& gains, const std::string& vehicle_id, const Mission& mission, const StackOptions& o);

  TickOutput tick(const TickInput& in) noexcept;

  /// The layers' hybrid I/O signatures (Section 3.2-3.4, 5.2) as this stack composes them.
  static std::vector<HybridSignature> signatures(bool follower);
  static std::vector<std::string> external_inputs();
  const VehicleGains& gains() const { return *v_; }
  /// The time constant of the lag its formation command is broadcast through (TickOutput::broadcast_velocity); 0 without a formation.
  double broadcast_lag_s() const { return broadcast_lag_s_; }
  /// Where the stack reads each role (sized from the gain set at construction).
  const SignalMap& signals() const { return regulation_.signals(); }

 private:
  const VehicleGains* v_;
  SupervisionLayer supervision_;
  double drag_limit_m_;  ///< Mission::hold_drag_limit_m
  CoordinationLayer coordination_;
  RegulationLayer regulation_;
  EnvelopeMonitor monitor_;
  std::optional<FormationInterface> formation_;
  FaultCause fault_ = FaultCause::None;
  int supervision_every_, coordination_every_;
  long tick_ = 0;
  RegulationCommand held_;
  double broadcast_lag_s_ = 0;  ///< FormationGains::smoothing_s, for a vehicle with a formation
  bool broadcasting_command_ = false;
  double broadcast_t_ = 0;
  Eigen::Vector3d broadcast_ = Eigen::Vector3d::Zero();
};

}  // namespace hfc::flight
