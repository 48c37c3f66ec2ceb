#pragma once
// The obstacle clearance of a reconfiguration's or a formation's flight,
// certified at design time (`hfc-design reconfigure SPEC --obstacles
// SCENARIO`, `hfc-design followers SPEC --obstacles SCENARIO`, docs/des.md
// "Obstacles"): every vehicle of the scenario against every declared
// obstacle, over the whole flight. The leader is bounded about its nominal
// track (its mission's commanded velocity integrated from its initial
// position), each follower about that track plus the slot of each stage of
// the plan over the times the stage may be flown; the geometry is decided
// twice (analysis/obstacle_clearance.hpp).
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "analysis/obstacle_clearance.hpp"
#include "design/reconfiguration_design.hpp"

namespace hfc {

struct ObstacleCertificate {
  std::string scenario;
  double separation_m = 0;  ///< the scenario's: every vehicle at least this clear of every obstacle's surface
  /// The leader's nominal track: at its initial position until its mission
  /// starts, then at its Vel tasks' commanded velocity.
  analysis::NominalTrack leader_track;
  /// How far an estimate or a true position may be from the nominal track,
  /// and what adds up to it (m). a: one receiver's absolute GPS error at
  /// `sigmas` (own and common, sqrt 2 for the plane); the hold band sqrt 2 b
  /// per entry into a velocity mode; the speed bound V = sqrt 2 velocity_max
  /// over the sensor delay and sample period, and over the coordination step.
  struct Margins {
    double gps_m = 0;              ///< a
    double hold_band_m = 0;        ///< sqrt 2 b, per entry
    double leader_estimate_m = 0;  ///< the leader's estimate from its nominal track (hold reference from nominal + band)
    double leader_true_m = 0;      ///< the leader's true position from its nominal track
    double follower_m = 0;         ///< a follower's true position from (the nominal track + slot + its cells)
    double speed_bound_m_s = 0;    ///< V
    int leader_entries = 0;        ///< Vel tasks (each entry restarts the hold reference at the estimate)
  } margins;
  /// The farthest the band may drag the leader's hold reference off its
  /// nominal track (flight::CoordinationLayer::hold_drag_m) with every
  /// clearance still at least the separation: the least clearance's excess
  /// over it (a drag moves the leader and every follower's partition alike).
  /// The GPS error drags it (measured: 1.5 to 3.8 m in 560 s of the wedge's
  /// obstacle flights, seeds 1 to 5), so the flight measures it against this
  /// (the run summary's hold_reference_drag_m); negative when not certified.
  double leader_drag_tolerance_m = 0;
  /// The steady horizontal wind the leader's position hold rejects without
  /// dragging its reference once settled (design's
  /// position_hold_wind_authority: linear model, every heading and wind
  /// direction; a wind's onset, turbulence and the GPS error's drag not in
  /// it). 0 for a virtual leader.
  double leader_hold_wind_m_s = 0;
  /// The scenario's strongest declared steady wind (its wind steps,
  /// horizontally; m/s). Above leader_hold_wind_m_s the leader's drag grows
  /// for as long as it blows, and its mission's limit then ends the flight in
  /// HoldDrag: said, not a verdict (how soon depends on the wind's excess).
  double scenario_wind_m_s = 0;
  /// The leader's mission as the certificate takes it (the scenario's), with
  /// hold_drag_limit_m = leader_drag_tolerance_m: flown, it raises the fault
  /// HoldDrag when the assumption is lost (flight::Mission). Null when not
  /// certified or for a virtual leader (it does not fly).
  std::string leader_id;
  nlohmann::json leader_mission;
  /// One vehicle's least clearance to one obstacle (the least over the stages for a follower).
  struct Entry {
    std::string vehicle, obstacle;
    int stage = -1;  ///< the follower's stage it comes from (-1: the leader)
    double from_s = 0, to_s = 0;  ///< that stage's window (to_s may be +inf)
    double reach_m = 0;           ///< cells + margin (follower) or margin (leader)
    analysis::WindowClearance clearance;
    bool clear = false;  ///< clearance.closed_m > separation_m (with no drag of the leader's hold reference)
  };
  std::vector<Entry> entries;  ///< the leader's per obstacle (none for a virtual leader: it does not fly), then each follower's
  /// Per follower (the plan's order), per stage: the window it may fly the
  /// stage in, the slot as offset, and its reach (cells + follower_m): the
  /// tube it is certified to stay in (tested against flights).
  std::vector<std::vector<analysis::ClearanceWindow>> windows;
  bool certified = false;
  std::string assumes;
};

/// Throws DesignError naming the scenario and what it cannot certify: a
/// leader task other than Vel, no horizontal position hold, followers or
/// missions other than the plan's, starts or GPS other than the flight
/// binding's, no obstacles. A clearance below the separation is a verdict.
ObstacleCertificate certify_obstacle_clearance(const ReconfigurationReport& plan, const std::string& scenario_file);
/// The same for a formation keeping its gain set's slots (`hfc-design
/// followers SPEC --obstacles SCENARIO`): one stage, the whole flight, each
/// follower within the rings of its starts; the followers' missions must be
/// Formation tasks at their slots. Refused for a chain and without a flight binding.
ObstacleCertificate certify_obstacle_clearance(const MultiFollowerReport& formation, const std::string& scenario_file);

nlohmann::json to_json(const ObstacleCertificate& c);  ///< the plan's `obstacles` member (docs/des.md)
/// The leader's mission, as DIR/LEADER.json (written atomically); nothing
/// when there is none (not certified, a virtual leader). Returns the path or "".
std::string write_leader_mission(const ObstacleCertificate& c, const std::string& dir);
std::string to_text(const ObstacleCertificate& c);

}  // namespace hfc
