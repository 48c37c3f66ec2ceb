#pragma once
// The coordination layer H_P1 (Section 3.3): its modes and their reference
// generators f_*. Each mode commands the regulation layer in pc (Start, PathZ,
// PathC, Ascend, Hover, Descend) or vc (Vel, Emergency) mode, as Y_DP1 of the
// thesis. The references are generated from the position and heading at the
// moment the mode was entered. Real-time: noexcept, no allocation.
#include <cstdint>
#include <limits>

#include "flight/envelope_monitor.hpp"
#include "flight/gain_set.hpp"
#include "flight/vehicle_types.hpp"

namespace hfc::flight {

enum class CoordinationMode : std::uint8_t { Start, PathZ, PathC, Ascend, Hover, Vel, Descend, Emergency, FormationVel };
const char* to_string(CoordinationMode m) noexcept;

/// Whether Emergency, entered for `cause`, also holds the position where it
/// began (with a set's position hold; docs/flight.md "Emergency"): only for a
/// lost link, an external abort or a dragged hold (HoldDrag: the wind has
/// moved the vehicle off its plan's track, and stopping over the ground is
/// what limits how far), where the vehicle and its estimate are sound and zero
/// velocity alone drifts with the wind (towards its neighbours); never for an envelope breach, where an added position demand
/// could prolong the excursion, nor for a sensor fault, whose estimate the
/// hold would have to trust.
bool emergency_holds_position(FaultCause cause) noexcept;

class CoordinationLayer {
 public:
  explicit CoordinationLayer(const CoordinationParameters& p) : p_(p) {}

  /// cmd_*: enter `mode` now (from the estimate `x`); `height_m` for Ascend/Descend,
  /// `radius_m` for PathC (0: the gain set's circle_radius); `cause` for
  /// Emergency (emergency_holds_position).
  void enter(CoordinationMode mode, const StateEstimate& x, double height_m = 0, double radius_m = 0,
             FaultCause cause = FaultCause::None) noexcept;
  /// The regulation command for time `t`. FormationVel passes `formation_velocity`
  /// (ground frame, m/s) through in vc mode with zero yaw rate. With position
  /// hold (hold_axes), Vel and FormationVel also give a position reference on
  /// the held axes: the entry position plus the integral of the commanded
  /// velocity, kept within hold_band of the vehicle's position; in FormationVel
  /// a finite `formation_height` (a 2-D follower's desired height,
  /// FormationInterface::Output) replaces the integral on z.
  RegulationCommand step(const StateEstimate& x, double t, const Eigen::Vector3d& formation_velocity = Eigen::Vector3d::Zero(),
                         double formation_height = std::numeric_limits<double>::quiet_NaN()) noexcept;

  CoordinationMode mode() const noexcept { return mode_; }
  /// Ascend/Descend: the target height is reached (within position_capture).
  bool done() const noexcept { return done_; }
  /// pc modes: the position reference of the last step.
  const Eigen::Vector4d& reference() const noexcept { return last_.reference; }
  /// Position hold: the farthest, horizontally, the band has moved the hold
  /// reference off the entry position plus the integral of the commanded
  /// velocity (the norm of the clamps' summed displacements since
  /// construction, its largest over every step; m). A mode's entry restarts
  /// the reference at the estimate, within the band of it, and the sum runs
  /// on across entries, so the reference is within this plus the band per
  /// later entry of the first entry's nominal track: what an obstacle
  /// certificate takes of the leader (docs/des.md "Obstacles"), measured here.
  double hold_drag_m() const noexcept { return hold_drag_m_; }

 private:
  CoordinationParameters p_;
  CoordinationMode mode_ = CoordinationMode::Start;
  Eigen::Vector3d entry_ = Eigen::Vector3d::Zero();
  double entry_psi_ = 0, entry_t_ = 0, height_ = 0, radius_ = 0;
  Eigen::Vector3d hold_reference_ = Eigen::Vector3d::Zero();  ///< position hold: the integral of the commanded velocity
  double hold_t_ = 0;                                          ///< when it was last integrated
  Eigen::Vector2d hold_drag_ = Eigen::Vector2d::Zero();  ///< the clamps' summed displacement since construction
  double hold_drag_m_ = 0;                               ///< hold_drag_m()
  double hold_heading_ = 0;  ///< heading hold: the integral of the commanded yaw rate (rad)
  bool entered_ = false, done_ = false;
  bool emergency_hold_ = false;  ///< Emergency with the position held (emergency_holds_position)
  RegulationCommand last_;
};

}  // namespace hfc::flight
