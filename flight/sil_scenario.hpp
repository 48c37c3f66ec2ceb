#pragma once
// Scenarios flown against software-in-the-loop helicopters, in one process:
// every vehicle's stack ticks at the control rate in simulated time (as fast
// as the CPU allows), each against its own SIL plant (the scenario's "plant":
// nonlinear by default, or the linear design model); the leader's state
// reaches the follower as a link message each tick. Scenario file format:
// docs/flight.md (hfc.scenario/1). Each run writes one telemetry log per
// vehicle and a summary JSON.
#include <cmath>
#include <functional>
#include <limits>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "common/load_result.hpp"
#include "flight/gain_set.hpp"
#include "flight/mission.hpp"
#include "flight/sil_plant.hpp"
#include "flight/vehicle_stack.hpp"

namespace hfc::flight {

/// Limits of a scenario file, checked at load (docs/flight.md).
inline constexpr double kMaxScenarioDuration_s = 86400;
inline constexpr std::size_t kMaxScenarioVehicles = 16;

struct ScenarioVehicle {
  std::string id, mission_file;
  Mission mission;
  bool virtual_fixed = false;  ///< a virtual leader standing still at its initial position (Section 5.4, test 1)
  Eigen::Vector3d initial_position = Eigen::Vector3d::Zero();
  double initial_psi = 0;
  double start_mission_s = 0;  ///< when the ground station sends StartMission
};

/// A declared obstacle: a vertical cylinder (of unbounded height) that no
/// vehicle may come nearer than the scenario's separation (docs/flight.md).
struct Obstacle {
  std::string id;
  Eigen::Vector2d center_m = Eigen::Vector2d::Zero();  ///< north, east
  double radius_m = 0;
};
inline constexpr std::size_t kMaxScenarioObstacles = 64;

struct ScenarioEvent {
  enum class Kind { Fault, KillLink } kind = Kind::Fault;
  double time_s = 0;
  std::string vehicle;  ///< Fault: who receives it; KillLink: whose transmissions stop
};

/// The leader-to-follower link of an in-process run: each message the leader
/// sends is lost with `loss_probability` (one draw per message, from the
/// scenario's seed) and reaches the followers `latency_s` later (whole control
/// ticks); the followers hold the newest message that arrived.
struct LinkOptions {
  double loss_probability = 0, latency_s = 0;
  bool active() const noexcept { return loss_probability > 0 || latency_s > 0; }
};

/// Factors on the rigid body's mass and inertia (the nonlinear plant; 0.5 to 2).
struct AirframeScale {
  double mass = 1, inertia = 1;
};

struct Scenario {
  std::string file, name, description, model_file;
  PlantKind plant = PlantKind::Nonlinear;  ///< what the vehicles fly against
  std::optional<RigidBody> rigid_body;     ///< the nonlinear plant's airframe data (loaded with the scenario, scaled)
  AirframeScale airframe_scale;
  LinkOptions link;
  double duration_s = 0, control_rate_hz = 50;
  SilOptions sil;                      ///< gps_sigma_m is each receiver's own error here
  double gps_common_sigma_m = 0;       ///< the error shared by receivers close together
  std::vector<ScenarioVehicle> vehicles;
  std::vector<ScenarioEvent> events;
  double thesis_time_to_ring1_s = -1;  ///< for the summary's comparison, where the thesis states it
  /// The least distance two vehicles' true positions may come to (m; 0: none
  /// declared): the summary judges every pair against it.
  double separation_m = 0;
  std::vector<Obstacle> obstacles;     ///< judged against separation_m (0: against contact)
  StackOptions stack;                  ///< layer rates (supervision_every, coordination_every ticks)
};

/// The SIL options of the scenario's vehicle `index`: its start and a seed of its own
/// (the same in-process and in a vehicle process, so both fly the same helicopter).
SilOptions vehicle_sil_options(const Scenario& s, int index);

/// The GPS error common to the scenario's receivers (they are close together):
/// Gauss-Markov with gps_common_sigma_m and the scenario's correlation time,
/// drawn from the scenario's seed, one step per control tick.
class CommonGpsError {
 public:
  explicit CommonGpsError(const Scenario& s);
  const Eigen::Vector3d& step() noexcept;  ///< advances one control tick

 private:
  std::mt19937_64 rng_;
  std::normal_distribution<double> normal_{0.0, 1.0};
  Eigen::Vector3d e_;
  double a_, b_;
};

/// Every mission's own Formation offsets (`offset_m`: the missions of the
/// collision scenarios) judged as a gain set's are: |offset| within the
/// airframe's formation_offset_min_m .. max_m (the model file's onboard
/// limits; flight/airframe.hpp). "" or the refusal naming the vehicle, mission
/// file and task. Every executive calls it before flying.
std::string check_mission_offsets(const Scenario& s);

using ScenarioLoad = common::LoadResult<Scenario>;
ScenarioLoad load_scenario(const std::string& path);
/// The scenario in `text`, as if read from `path` (relative file names resolve against its folder).
ScenarioLoad parse_scenario(std::string_view text, const std::string& path);

struct VehicleRunSummary {
  std::string id, log_file;
  std::vector<std::pair<double, CoordinationMode>> mode_timeline;  ///< (t, mode) at each change
  SupervisionLayer::Phase final_phase = SupervisionLayer::Phase::Idle;
  FaultCause fault = FaultCause::None;  ///< the first fault raised (None: no fault)
  double fault_time_s = -1, emergency_time_s = -1;
  double peak_servo_rad = 0;
  long saturated_ticks = 0, invariant_violation_ticks = 0;
  /// Position hold: how far the band moved the hold reference off the integral of the commanded
  /// velocity, summed (CoordinationLayer::hold_drag_m; 0: never). An obstacle certificate tolerates its
  /// leader_drag_tolerance_m for the leader, and the leader's mission it writes raises HoldDrag past it.
  double hold_reference_drag_m = 0;
  /// Per pc mode, from 5 s after each entry: the largest horizontal |reference - estimate|, m.
  std::vector<std::pair<std::string, double>> worst_tracking_error_m;
  // followers
  /// A Formation task that moved the slot (a reconfiguration): when, the new offset, and how long until
  /// ring 1 of the new slot (-1: never). The "after ring 1" figures below pause from each one until then.
  struct Reconfiguration {
    double t_s = 0;
    Eigen::Vector3d offset_m = Eigen::Vector3d::Zero();
    double time_to_ring1_s = -1;
  };
  std::vector<Reconfiguration> reconfigurations;
  double time_to_ring1_s = -1, final_distance_m = -1, final_true_distance_m = -1;
  /// Where time_to_ring1_s starts from: the cell (flat index, formation_interface.hpp) the estimate was
  /// confirmed in at the first tick in formation, when, and the slot then judged (-1: never in formation). A
  /// campaign sets the time against the abstraction's bound for that start (analysis/reach_time.hpp).
  int formation_start_cell = -1;
  double formation_start_s = -1;  ///< when (s)
  Eigen::Vector3d formation_start_offset_m = Eigen::Vector3d::Zero();
  double worst_distance_after_ring1_m = -1, worst_true_distance_after_ring1_m = -1;
  double min_true_separation_m = -1;     ///< the closest the true follower came to the true leader (3-D); -1: no leader
  /// The least v_max - |u| over the ticks in formation, u the commanded field (the command less the
  /// leader's velocity as received), in the bound's norm (ball: Euclidean, box: largest component);
  /// NaN: never in formation.
  double velocity_bound_margin_m_s = std::numeric_limits<double>::quiet_NaN();
  bool left_ring1_after_reaching = false;
  int max_ring_after_ring1 = 0;          ///< the outermost ring the estimate reached after first reaching ring 1
  double ring1_time_fraction = -1;       ///< of the time after first reaching ring 1
  int detections = 0, alarms = 0, resynchronisations = 0;
  /// Shared vertices that took the new value at a switch instead of blending (Theorem 9's continuity
  /// given up where the blend would have crossed a blocked facet; formation_interface.hpp).
  int blend_cuts = 0;
  /// Resynchronisations per detection: the crossings the supervisor's model did not predict (0 without detections).
  double off_model_detection_share() const { return detections > 0 ? static_cast<double>(resynchronisations) / detections : 0.0; }
  double min_command_delay_after_crossing_s = -1, min_detection_spacing_s = -1;
  std::vector<std::pair<double, std::string>> region_timeline;  ///< (t, "R(i,j)") at each confirmed crossing
  // tick timing (wall clock, not in the log: the log is bit-identical between runs)
  double tick_p50_us = 0, tick_p99_us = 0, tick_max_us = 0;
  long ticks = 0, overruns = 0;
  PlantExcursions excursions;  ///< of the true state, and where the linear model stops describing the plant
};

/// Two flying vehicles' closest approach (true positions, every control tick).
struct PairSeparation {
  std::string a, b;  ///< vehicle ids, in scenario order
  /// NaN once a distance was not a number (a true state gone non-finite): sticky, and a violation of any limit.
  double min_true_separation_m = std::numeric_limits<double>::infinity();
  double t_s = -1;   ///< when (for NaN: the first tick it was)
  /// One tick's distance d at time t: a smaller d, or the first NaN, is kept.
  void record(double d, double t);
  bool lost() const { return std::isnan(min_true_separation_m); }
};

/// A flying vehicle's closest approach to an obstacle: the horizontal distance
/// of its true position to the cylinder's surface (negative inside), every tick.
struct ObstacleClearance {
  std::string vehicle, obstacle;
  /// NaN once a distance was not a number: sticky, and a violation.
  double min_clearance_m = std::numeric_limits<double>::infinity();
  double t_s = -1;
  void record(double d, double t);
  bool lost() const { return std::isnan(min_clearance_m); }
};

struct RunSummary {
  std::string scenario, gain_set_digest;
  double separation_m = 0;            ///< the scenario's limit (0: none declared)
  std::vector<PairSeparation> pairs;  ///< every pair of flying vehicles
  /// The pairs that came closer than separation_m, or whose distance was lost (NaN); none without a limit.
  int separation_violations() const;
  std::vector<ObstacleClearance> clearances;  ///< every flying vehicle and obstacle
  /// The clearances below separation_m (0 without a limit: inside the obstacle), or lost.
  int obstacle_violations() const;
  PlantKind plant = PlantKind::Nonlinear;
  double duration_s = 0, wall_s = 0;
  double thesis_time_to_ring1_s = -1;  ///< the scenario's thesis figure, if it states one
  std::vector<VehicleRunSummary> vehicles;
  std::string json() const;  ///< documented in docs/flight.md
};

struct RunOptions {
  /// Telemetry logs (out_dir/<vehicle>.log) and per-tick timings (.ticks) beside them;
  /// without them nothing is written (campaigns fly thousands of samples).
  bool write_logs = true;
};

/// Flies the scenario; logs go to out_dir/<vehicle>.log. `progress` gets a line per 10 % of the run.
RunSummary run_scenario(const Scenario& s, const GainSet& g, const std::string& out_dir,
                        const std::function<void(const std::string&)>& progress = {}, const RunOptions& options = {});

}  // namespace hfc::flight
