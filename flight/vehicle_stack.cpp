#include "flight/vehicle_stack.hpp"

#include <cmath>
#include <limits>
#include <stdexcept>

namespace hfc::flight {

namespace {
const VehicleGains& vehicle_of(const GainSet& g, const std::string& id) {
  const VehicleGains* v = g.vehicle(id);
  if (!v) throw std::invalid_argument("the gain set has no vehicle \"" + id + "\"");
  return *v;
}
}  // namespace

std::vector<HybridSignature> VehicleStack::signatures(bool follower) {
  std::vector<HybridSignature> h = {
      {"H_S1", {"Idle", "Task_k", "Finished", "Emergency_s"}, {"clock_s"}, {"StartMission", "Fault", "V_P1", "done_P1", "ring_1"}, {"cmd_task"}},
      {"H_P1",
       {"Start_p", "PathZ_p", "PathC_p", "Ascend_p", "Hover_p", "Vel_p", "Descend_p", "Emergency_p", "Formation_p"},
       {"x_r", "y_r", "z_r", "psi_r"},
       {"cmd_task", "x_out", "V_rel_follower"},
       {"cmd_V", "cmd_P", "r", "V_P1", "done_P1"}},
      {"H_R", {"start", "vc", "pc"}, {"x_in", "x_out_state"}, {"cmd_V", "cmd_P", "r", "x_in_measured", "x_out_measured"}, {"u", "x_out", "V_R"}},
  };
  if (follower)
    h.push_back({"H_F", {"detecting", "confirming"}, {"candidate_clock_s", "smoothing_clock_s"},
                 {"x_out", "leader_state", "supervisor_table"}, {"V_rel_follower", "d_hat", "C", "ring_1"}});
  else
    h[0].inputs.pop_back(), h[1].inputs.pop_back();  // a leader has no formation interface: no ring 1, no formation velocity
  return h;
}

std::vector<std::string> VehicleStack::external_inputs() {
  return {"StartMission", "Fault", "x_in_measured", "x_out_measured", "leader_state", "supervisor_table"};
}

VehicleStack::VehicleStack(const GainSet& gains, const std::string& id, const Mission& mission, const StackOptions& o)
    : v_(&vehicle_of(gains, id)), supervision_(mission), drag_limit_m_(mission.hold_drag_limit_m), coordination_(v_->coordination), regulation_(*v_),
      monitor_(v_->envelope, o.monitor, regulation_.signals()), supervision_every_(o.supervision_every), coordination_every_(o.coordination_every) {
  if (supervision_every_ < 1 || coordination_every_ < 1) throw std::invalid_argument("layer rates: supervision_every and coordination_every must be >= 1");
  bool needs_formation = false;
  for (const MissionTask& t : mission.tasks) needs_formation = needs_formation || t.mode == CoordinationMode::FormationVel;
  if (needs_formation && !v_->formation)
    throw std::invalid_argument("vehicle \"" + id + "\": its mission has a Formation task but its gain set has no formation");
  if (mission.hold_drag_limit_m > 0 && (v_->coordination.hold_axes & (kHoldX | kHoldY)) != (kHoldX | kHoldY))
    throw std::invalid_argument("vehicle \"" + id + "\": its mission has hold_drag_limit_m but its gain set holds no horizontal position (coordination.hold_axes): the limit could never trip");
  if (v_->formation) formation_.emplace(*v_->formation, o.formation), broadcast_lag_s_ = v_->formation->smoothing_s;
  const std::string bad = composability_violations(signatures(formation_.has_value()), external_inputs());
  if (!bad.empty()) throw std::invalid_argument("the layers are not composable (Definition 1):\n" + bad);
}

TickOutput VehicleStack::tick(const TickInput& in) noexcept {
  TickOutput out;
  if (in.start_mission) supervision_.start_mission();
  FaultCause cause = in.fault ? FaultCause::External : monitor_.check(in.estimate, in.t, in.last_ground_message_s);
  // The drag of the last step: known one tick late, by at most a tick's travel.
  if (cause == FaultCause::None && drag_limit_m_ > 0 && coordination_.hold_drag_m() > drag_limit_m_) cause = FaultCause::HoldDrag;
  // The formation layer runs while its task does (it needs the leader's state).
  Eigen::Vector3d formation_velocity = Eigen::Vector3d::Zero();
  double formation_height = std::numeric_limits<double>::quiet_NaN();
  bool in_ring1 = false;  // this tick's estimate, in the running task's frame (set_offset takes effect at the next step)
  if (formation_ && coordination_.mode() == CoordinationMode::FormationVel) {
    out.formation = formation_->step(in.t, in.estimate, in.leader);
    out.formation_active = true;
    formation_velocity = out.formation.velocity;
    formation_height = out.formation.desired_height;
    in_ring1 = out.formation.ring == 1;
    if (cause == FaultCause::None && (out.formation.link == LinkState::Lost || out.formation.link == LinkState::NeverHeard))
      cause = FaultCause::LeaderLinkLost;
  }
  if (cause != FaultCause::None && fault_ == FaultCause::None) fault_ = cause;
  if (fault_ != FaultCause::None) supervision_.fault();
  MissionTask next;
  const bool supervise = tick_ % supervision_every_ == 0 || (fault_ != FaultCause::None && supervision_.phase() != SupervisionLayer::Phase::Emergency);
  bool entered = false;
  if (supervise && supervision_.step(in.t, coordination_.done(), in_ring1, next)) {
    coordination_.enter(next.mode, in.estimate, next.height_m, next.radius_m, fault_);
    if (formation_ && next.mode == CoordinationMode::FormationVel)
      formation_->set_offset(next.has_offset ? next.offset_m : v_->formation->desired_offset_m);
    entered = true;
  }
  // The formation velocity is the interface layer's output: it passes at the control rate.
  if (entered || tick_ % coordination_every_ == 0 || coordination_.mode() == CoordinationMode::FormationVel)
    held_ = coordination_.step(in.estimate, in.t, formation_velocity, formation_height);
  ++tick_;
  out.regulation = held_;
  regulation_.step(in.estimate, out.regulation, out.servo);
  out.coordination = coordination_.mode();
  out.hold_drag_m = coordination_.hold_drag_m();
  out.phase = supervision_.phase();
  out.task = supervision_.task();
  out.fault = fault_;
  // What it measures, if the estimate has the model's size (one that has not is faulted: SensorLayout);
  // NaN otherwise, which a receiver drops (take_leader_state).
  const Eigen::Vector3d measured = in.estimate.x.size() == signals().states
                                       ? ground_velocity(in.estimate, signals())
                                       : Eigen::Vector3d::Constant(std::numeric_limits<double>::quiet_NaN());
  if (out.formation_active) {
    if (!broadcasting_command_ || !broadcast_.allFinite()) broadcasting_command_ = true, broadcast_ = measured, broadcast_t_ = in.t;
    const double dt = in.t - broadcast_t_;
    const double a = broadcast_lag_s_ > 0 && dt >= 0 && dt < 1e6 ? -std::expm1(-dt / broadcast_lag_s_) : 1.0;
    // A non-finite command (a non-finite estimate, which the monitor faults this tick) is not taken into
    // the lag: it would stay there for as long as the formation runs.
    if (out.formation.velocity.allFinite() && broadcast_.allFinite()) broadcast_ += a * (out.formation.velocity - broadcast_);
    broadcast_t_ = in.t;
    out.broadcast_velocity = broadcast_;
  } else {
    broadcasting_command_ = false;
    out.broadcast_velocity = measured;
  }
  return out;
}

}  // namespace hfc::flight
