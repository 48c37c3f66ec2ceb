#pragma once
// The follower's formation interface layer (Sections 5.2-5.3): the detector
// turns the position relative to the desired one into region-crossing events
// d(from>to), confirmed once the new region has held for tau_d (Section
// 5.3.1: a new actuation command no earlier than tau_d after the crossing,
// which also rules out Zeno behaviour) and the estimate lies the gain set's
// detection band beyond the cell it left (hysteresis against GPS error; an estimate then still within the
// band of a cell the supervisor expects enters that one: the error, not the follower, decides between the
// two cells of a crossing near a vertex), and raises the collision alarm C when
// the leader lies on the follower's way in (same sector, an inner ring); the
// supervisor stepper issues the next label; the actuator turns (cell, label)
// into the multi-affine relative velocity of the gain set's vertex table,
// rotating changed vertex values smoothly over Delta t (Theorem 9). The
// follower flies V_leader + V_rel.
//
// A blend keeps the abstraction only if it starts inside the conditions of the
// facets the new entry blocks (those the supervisor does not expect a crossing
// of next): the conditions are open half-spaces through the origin, and the
// shortest arc between two vectors inside them stays inside. A start outside
// (an interrupted blend, or the 3-D partition's polar axis, where every
// sector's facets meet) would let the field cross a blocked facet for part of
// Delta t, so that vertex takes the new value at once: continuity given up
// there, the bisimulation of Theorem 4 kept (Output::blend_cuts counts them;
// the export reports where they can occur, analysis/switch_blends.hpp).
//
// Link loss (documented policy, docs/flight.md): leader data older than
// link_hold_s -> follow the leader extrapolated from its last state (holds
// the formation relative to it); older than link_lost_s -> LinkLost, which the
// stack turns into a Fault (Emergency: stop and hover).
//
// Real-time: step() is noexcept and allocates nothing; construction allocates.
#include <array>
#include <cstdint>
#include <limits>
#include <optional>
#include <vector>

#include "flight/gain_set.hpp"
#include "flight/supervisor_stepper.hpp"
#include "flight/vehicle_types.hpp"
#include "synthesis/formation/polar_partition.hpp"
#include "synthesis/formation/spherical_controllers.hpp"
#include "synthesis/formation/spherical_partition.hpp"

namespace hfc::flight {

/// What the follower hears from the leader over the inter-vehicle link.
struct LeaderLink {
  bool received = false;  ///< at least one message so far
  double time_s = 0;      ///< when the leader's state was measured
  Eigen::Vector3d position = Eigen::Vector3d::Zero(), velocity = Eigen::Vector3d::Zero();
};

/// Why a received leader state was not taken (None: it was).
/// NotReference: a state from a vehicle other than the follower's chain reference (over UDP).
enum class LeaderDrop : std::uint8_t { None, NonFinite, Future, NotNewer, Implausible, NotReference };
inline constexpr int kLeaderDropCount = 6;
const char* to_string(LeaderDrop d) noexcept;

/// Takes a received leader state into the link, or says why not: a
/// non-finite number, a time stamp more than `max_lead_s` ahead of `now`, a
/// state not newer than the one held (a replay would move the leader back or
/// revive a dead link), or a jump farther than the leader could have flown
/// since the held state (`max_speed_m_s` times the time between them, plus
/// `jump_allowance_m` for the two estimates' errors). Real-time safe.
LeaderDrop take_leader_state(LeaderLink& link, double time_s, const Eigen::Vector3d& position, const Eigen::Vector3d& velocity, double now,
                             double max_lead_s, double max_speed_m_s = std::numeric_limits<double>::infinity(),
                             double jump_allowance_m = 0) noexcept;

struct FormationOptions {
  double link_hold_s = 1.0, link_lost_s = 5.0;
};

enum class LinkState : std::uint8_t { Fresh, Holding, Lost, NeverHeard };

class FormationInterface {
 public:
  struct Output {
    Eigen::Vector3d velocity = Eigen::Vector3d::Zero();  ///< V_follower, ground frame (z up)
    Eigen::Vector3d relative = Eigen::Vector3d::Zero();  ///< position relative to the desired one (partition frame)
    double distance = 0;        ///< |relative|, m
    int cell = -1, ring = 0, label = -1, supervisor_state = -1;
    bool detection = false;     ///< a crossing was confirmed this step
    bool alarm = false;         ///< C was raised this step
    bool outside_horizon = false;
    LinkState link = LinkState::NeverHeard;
    double last_crossing_s = -1, last_command_s = -1;  ///< for the (5.2) time-sequencing check
    int resynchronisations = 0;  ///< so far: confirmed crossings the supervisor did not expect (it restarts in the new cell)
    int blend_cuts = 0;          ///< so far: shared vertices that took the new value at a switch (a blend from there would cross a blocked facet)
    /// 2-D: the desired height (z up), the leader's (extrapolated as the
    /// velocity is) plus the offset's; the abstraction leaves it open, a
    /// position hold on z closes it (coordination_layer.hpp). 3-D: NaN (the
    /// spherical partition controls the height).
    double desired_height = std::numeric_limits<double>::quiet_NaN();
  };

  /// Preconditions: `g` comes from a verified gain set and outlives this object.
  FormationInterface(const FormationGains& g, const FormationOptions& o);

  Output step(double t, const StateEstimate& own, const LeaderLink& leader) noexcept;
  /// The desired position relative to the leader (ground frame, z up); the gain set's by default.
  /// A different offset once running (a mission's reconfiguration) is a new partition frame: the
  /// supervisor restarts at the next step in the cell the estimate is in there, as at the first step,
  /// and the field starts afresh (its vertices belong to the old frame); not a resynchronisation.
  void set_offset(const Eigen::Vector3d& offset) noexcept;

 private:
  static constexpr int kMaxVertices = 8;
  using Vertex = Eigen::Vector3d;  // 2-D values use x, y

  /// The flat cell index of x (partition frame), with its ring, sector and cone (2-D: cone 1).
  int locate(const Eigen::Vector3d& x, bool& outside, int& ring, int& sector, int& cone) const noexcept;
  int detection_event(int from, int to) const noexcept;
  /// The detection event the supervisor's state enables out of the confirmed cell (or, keeping ring 1, into
  /// any cell) whose target lies nearest to x, if nearer than the detection band; -1 if none.
  int expected_detection_within_band(const Eigen::Vector3d& x) const noexcept;
  /// How far x (partition frame) lies from a cell (0 inside; the partitions' distance_to_cell).
  double distance_to_cell(const Eigen::Vector3d& x, int cell) const noexcept;
  /// `after_state`: the supervisor state the command leads to (its expected crossings), -1 if none.
  void set_field(double t, int cell, int label, int after_state) noexcept;
  /// Whether u, shown at vertex m of `cell` under `label`, meets every blocked facet's condition there
  /// whose crossing the supervisor does not expect from `after_state`.
  bool keeps_blocked_facets(int cell, int label, int m, const Eigen::Vector3d& u, int after_state) const noexcept;
  Eigen::Vector3d field(double t, const Eigen::Vector3d& x) const noexcept;
  Vertex vertex_position(int cell, int m) const noexcept;

  const FormationGains& g_;
  FormationOptions o_;
  Eigen::Vector3d offset_;
  std::optional<formation::PolarPartition> polar_;
  std::optional<formation::SphericalPartition> sphere_;
  SupervisorStepper stepper_;
  std::vector<int> detection_offset_, detection_to_, detection_event_;  // per cell, its outgoing detections
  std::vector<int> keep_entry_event_;  // per cell: d(*>cell), the crossing into it while keeping (-1: none)
  int alarm_event_ = -1;
  // Per cell (blocked_offset_), the facets its entries block (Corollaries 2-3): the vertices each
  // condition applies at, the cell across it and the condition (2-D: c'u < 0; 3-D: facet_max < 0).
  struct BlockedFacet {
    unsigned vertices = 0;
    int side = -1;       // formation::Edge (2-D) or formation::Facet (3-D)
    int neighbour = -1;  // flat cell index, -1 beyond the horizon
    Eigen::Vector2d normal = Eigen::Vector2d::Zero();
    formation::FacetCondition facet{};
  };
  std::vector<int> blocked_offset_;
  std::vector<BlockedFacet> blocked_;
  std::vector<int> exit_side_;  // per label: the side it leaves through, -1 for C0
  int blend_cuts_ = 0;
  bool started_ = false, alarm_active_ = false;
  int confirmed_ = -1, candidate_ = -1, label_ = -1, field_cell_ = -1, resyncs_ = 0;
  double candidate_since_ = 0, switch_t_ = -1e300, last_crossing_ = -1, last_command_ = -1;
  std::array<Vertex, kMaxVertices> old_{}, new_{};
};

}  // namespace hfc::flight
