#pragma once
// Robustness campaigns (docs/campaign.md): Monte-Carlo samples of a campaign
// spec flown on the SIL plants, on every core, journaled so an interrupted
// campaign resumes where it stopped; aggregates with confidence intervals;
// and an optimisation-based worst-case search over the same uncertainty box
// (NLopt: a global method, then a local refinement), after Varga, Hansson and
// Puyou, "Optimization Based Clearance of Flight Control Laws" (2012).
//
// Reproducibility: sample i's box point and seeds depend only on the
// campaign's seed and i, and a sample's figures only on its scenario, so the
// aggregate is the same whatever the number of threads or the order in which
// samples finish (they are aggregated in index order).
#include <cstdint>
#include <functional>
#include <limits>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "design/campaign_spec.hpp"
#include "flight/gain_set.hpp"

namespace hfc::campaign {

/// One point of the box to fly: a Monte-Carlo sample or a search evaluation.
struct Point {
  long index = 0;          ///< sample index; search evaluations are numbered -1, -2, ...
  std::size_t scenario = 0;
  std::uint64_t seed = 0;  ///< the sample's own seed (noise seed = its low 32 bits, pattern seed = its high 32 bits)
  std::vector<double> u;   ///< in [0, 1]^d, box_coordinates order
  std::uint32_t noise_seed() const { return static_cast<std::uint32_t>(seed); }
  std::uint32_t pattern_seed() const { return static_cast<std::uint32_t>(seed >> 32); }
};

/// Monte-Carlo sample `index` (0 .. scenarios * samples - 1): scenario index / samples, u and seed from the campaign seed.
Point monte_carlo_point(const CampaignSpec& c, long index);

/// What one flight showed, judged over the scenario's followers (the worst of them).
struct SampleResult {
  Point point;
  std::vector<std::pair<std::string, double>> parameters;  ///< sample_parameters at the point
  bool reached = false;  ///< every follower reached ring 1
  bool kept = false;     ///< and none went beyond the kept ring afterwards
  std::string fault = "none";  ///< the first fault cause raised on any vehicle
  bool success = false;        ///< reached, kept, no fault, no separation lost, no obstacle violated
  double time_to_ring1_s = -1;            ///< the slowest follower; -1 if one never reached it
  /// The closest true approach (3-D) of any two vehicles: each follower to its leader (a fixed
  /// virtual one too) and every pair of flying vehicles (followers among themselves); -1: none.
  double min_true_separation_m = -1;
  /// A distance was not a number (a true state gone non-finite): the separation is not known,
  /// which is worse than any number (the sample fails; the aggregate's worst is "lost").
  bool separation_lost = false;
  /// (vehicle, obstacle) clearances below the scenario's separation, or lost (flight::RunSummary::obstacle_violations).
  int obstacle_violations = 0;
  /// The closest true horizontal approach of any flying vehicle to a declared obstacle's surface (m, negative
  /// inside); infinite: the scenario declares none. Lost (a distance not a number) is obstacle_clearance_lost.
  double min_obstacle_clearance_m = std::numeric_limits<double>::infinity();
  bool obstacle_clearance_lost = false;
  /// The largest hold-reference drag of the vehicles that fly no formation (the leader;
  /// VehicleRunSummary::hold_reference_drag_m): an obstacle certificate tolerates at most its
  /// leader_drag_tolerance_m (docs/des.md "Obstacles"), so a row shows whether it applies.
  double leader_hold_drag_m = 0;
  double keeping_error_m = -1;            ///< worst true distance to the desired position after ring 1; -1 if not reached
  double velocity_margin_m_s = std::numeric_limits<double>::quiet_NaN();  ///< the least v_max - |u| over followers; NaN: none in formation
  double saturation_share = 0;            ///< the largest share of ticks with a saturated servo, over vehicles
  long invariant_violation_ticks = 0;     ///< over vehicles
  /// Over followers: confirmed crossings, those the supervisor did not expect (resynchronisations), and the
  /// shared vertices whose switch blend the vehicle cut (docs/formation.md "Switch blends").
  long detections = 0, off_model_detections = 0, blend_cuts = 0;
  /// The flown time to ring 1 against the abstraction's bound for where it started
  /// (analysis/reach_time.hpp, recomputed from the gain set: design/gain_set_reach_time.hpp): the
  /// largest over the followers of time / the bound of their start region (-1: not judged, i.e. no
  /// follower that reached ring 1 from outside it with a finite bound). A follower that never reached
  /// it counts once the flight has outlasted its bound (the ratio then the flight's formation time over
  /// the bound: a lower bound of the true one). Above 1: a follower outlasted what the abstraction
  /// allows (the plant, the wind or the estimate took it off the model).
  double reach_bound_ratio = -1;
  double reach_bound_s = -1;  ///< that follower's bound (s)
  double duration_s = 0;

  /// The criterion as a number to minimise (docs/campaign.md): separation as
  /// it is, time and keeping error negated, an unreached formation at its penalty.
  double objective(Criterion c) const;
  /// What the worst samples are ranked by and the search minimises: the
  /// objective, less kFailurePenalty for a failed sample, so that every failure
  /// ranks below every success (failures first, then the worst criterion).
  double rank(Criterion c) const { return objective(c) - (success ? 0.0 : kFailurePenalty); }
  static constexpr double kFailurePenalty = 1e6;
  static constexpr double kLostSeparationObjective = 1e3;  ///< a lost separation's objective is its negative: below any distance
  nlohmann::json to_json() const;
  static SampleResult from_json(const nlohmann::json& j);  ///< throws DesignError on a malformed row
};

/// The scenario flown at `p` (file names absolute), labelled for its name.
nlohmann::json point_scenario(const CampaignSpec& c, const flight::GainSet& g, const Point& p);

/// Flies the point on its scenario's plant (no telemetry files unless log_dir is set).
SampleResult fly_point(const CampaignSpec& c, const flight::GainSet& g, const Point& p, const std::string& log_dir = "");

/// A binomial proportion's two-sided Clopper-Pearson interval (exact, never
/// narrower than the confidence asks): why this and not Wilson's, a certified
/// success rate must not be overstated.
struct Proportion {
  long successes = 0, trials = 0;
  double rate = 0, lo = 0, hi = 1;
};
Proportion clopper_pearson(long successes, long trials, double confidence);

struct Aggregate {
  long samples = 0, reached = 0, faults = 0;
  Proportion success;
  double time_to_ring1_p50_s = -1, time_to_ring1_p90_s = -1, time_to_ring1_max_s = -1;  ///< over samples that reached ring 1
  double worst_separation_m = -1;  ///< -1: no sample had two vehicles; NaN: a sample lost it (the first such in index order)
  long worst_separation_index = -1;
  /// The least SampleResult::min_obstacle_clearance_m: infinite, no scenario declares an obstacle; NaN, a sample lost it.
  double worst_obstacle_clearance_m = std::numeric_limits<double>::infinity();
  long worst_obstacle_clearance_index = -1;
  double worst_leader_hold_drag_m = 0;  ///< the largest SampleResult::leader_hold_drag_m
  long worst_leader_hold_drag_index = -1;  ///< its sample (-1: no drag in any)
  double worst_velocity_margin_m_s = std::numeric_limits<double>::quiet_NaN();  ///< NaN: no sample flew in formation
  long worst_velocity_margin_index = -1;
  double saturation_share_mean = 0, saturation_share_max = 0;
  long detections = 0, off_model_detections = 0, blend_cuts = 0;  ///< summed over samples
  long samples_with_blend_cuts = 0;
  /// Samples judged against the abstraction's time-to-ring-1 bound (SampleResult::reach_bound_ratio >= 0),
  /// those over it, and the largest ratio (-1: none judged) with its sample.
  long reach_bound_judged = 0, reach_bound_over = 0;
  double worst_reach_bound_ratio = -1;
  long worst_reach_bound_index = -1;
  std::map<std::string, long> faults_by_cause;
  std::vector<long> worst;  ///< indices, worst first: failures, then by the ranking criterion
};
/// Rows in index order (as run_campaign returns them).
Aggregate aggregate(const CampaignSpec& c, const std::vector<SampleResult>& rows);

struct SearchResult {
  std::string global_method;
  int evaluations = 0;
  SampleResult worst;  ///< the worst point found (global, then local)
  double monte_carlo_worst = 0;  ///< the worst rank over the first `evaluations` Monte-Carlo samples of each scenario (the same budget)
  long monte_carlo_worst_index = -1;
};

struct CampaignOptions {
  int threads = 0;         ///< 0: every core
  std::string out_dir;     ///< journal and results
  long max_new_samples = -1;  ///< stop after flying this many (as an interruption would); -1: all
  std::function<void(const std::string&)> progress;  ///< progress lines (rate and ETA)
  /// MPI: this process is rank `rank` of `ranks` and flies the samples i with i % ranks == rank.
  int rank = 0, ranks = 1;
};

struct CampaignResult {
  std::vector<SampleResult> rows;  ///< index order; all of them unless interrupted (or another rank's)
  bool complete = false;
  long resumed = 0, flown = 0;     ///< rows taken from the journal, rows flown now
  std::string digest;              ///< SHA-256 of the spec digest and the rows (hex)
  std::string spec_digest;         ///< what the journal is bound to
};

/// The digest a journal is bound to: the spec, every file its scenarios read, the gain set's digest.
std::string campaign_spec_digest(const CampaignSpec& c, const flight::GainSet& g);

/// Runs (or resumes) the Monte-Carlo part: every journal in out_dir
/// (samples.jsonl, samples.rank<R>.jsonl) is read first, then this rank flies
/// what none of them holds, appending each row to its own journal as it
/// finishes. Returns every row known to this process, sealed. Throws
/// DesignError for a journal of another campaign or a sample that cannot fly.
CampaignResult run_campaign(const CampaignSpec& c, const flight::GainSet& g, const CampaignOptions& o);

/// Sorts the rows by index (dropping repeats), sets `complete` and the digest (after merging ranks' rows).
void seal(const CampaignSpec& c, CampaignResult& r);

/// The worst-case search (sequential: NLopt's global methods ask one point at a time).
SearchResult worst_case_search(const CampaignSpec& c, const flight::GainSet& g, const std::vector<SampleResult>& monte_carlo,
                               const std::function<void(const std::string&)>& progress = {});

/// Writes samples.csv, samples.json, campaign.json (documented in docs/campaign.md) and the
/// replay scenarios worst/*.json into out_dir, each atomically.
void write_results(const CampaignSpec& c, const flight::GainSet& g, const CampaignResult& r, const Aggregate& a,
                   const std::optional<SearchResult>& search, const std::string& out_dir);

/// The campaign's verdict against its criteria ("" if it meets them, or states none; else why not).
std::string criteria_verdict(const CampaignSpec& c, const Aggregate& a);

}  // namespace hfc::campaign
