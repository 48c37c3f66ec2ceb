#pragma once
// A robustness campaign (docs/campaign.md, schema hfc.campaign/1): scenarios
// flown with one gain set over a box of declared uncertainties. Every
// uncertainty is one or two coordinates of the unit box u in [0, 1]^d; a
// Monte-Carlo sample draws u, the worst-case search (campaign.hpp) moves u on
// purpose, and both turn u into a concrete scenario the same way
// (`sample_scenario`), so any point either of them flew can be replayed by
// `hfc-fly run` from the scenario file written for it.
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "flight/sil_plant.hpp"

namespace hfc::campaign {

/// Limits of a campaign spec, checked at load.
inline constexpr long kMaxSamples = 10'000'000;
inline constexpr int kMaxSearchEvaluations = 100'000;

/// A closed interval [lo, hi]; empty (not declared) when !declared.
struct Interval {
  bool declared = false;
  double lo = 0, hi = 0;
  double at(double u) const { return lo + u * (hi - lo); }
};

/// What a campaign may vary (every field optional; docs/campaign.md).
struct Uncertainties {
  /// Model derivatives (SIL `plant.model_perturbation`): the perturbation's
  /// size is u * bound; its pattern comes from the sample's seed.
  flight::ModelPerturbation::Kind model_kind = flight::ModelPerturbation::Kind::None;
  double model_bound = 0;
  double mass_pct = 0, inertia_pct = 0;  ///< rigid body: factor 1 + (2u - 1) pct / 100
  Interval wind_speed_m_s;               ///< a horizontal step from a uniform direction
  Interval wind_time_s;                  ///< when the step comes (default: at 0)
  Interval turbulence_sigma_m_s;
  Interval gps_sigma_scale;              ///< factor on the scenario's own and common GPS sigma
  Interval ins_noise_scale;              ///< factor on the INS's velocity, rate and angle noise
  double initial_offset_m = 0;           ///< followers start uniformly in a disc of this radius around the scenario's start
  Interval command_delay_s;              ///< rounded to whole integration steps
  Interval link_loss_probability;
  Interval link_latency_s;               ///< rounded to whole control ticks
};

/// The clearance criterion the worst samples are ranked by and the search minimises.
enum class Criterion : std::uint8_t {
  MinSeparation,  ///< the closest true approach of a follower to the leader (m): smaller is worse
  TimeToRing1,    ///< time to reach ring 1 (s): longer is worse; never reached counts as twice the duration
  KeepingError,   ///< worst true distance to the desired position after ring 1 (m): larger is worse; never reached counts as 1e3 m
  VelocityMargin, ///< the least v_max - |u| of the commanded field (m/s): smaller is worse; never in formation counts as 0
  MinObstacleClearance,  ///< the closest true approach to a declared obstacle (m): smaller is worse; none declared counts as 1e9
  ReachBoundRatio,  ///< time to ring 1 over the abstraction's bound for the start (SampleResult::reach_bound_ratio): larger is worse; not judged counts as 0
};
const char* to_string(Criterion c) noexcept;

struct WorstCaseSearch {
  bool enabled = false;
  Criterion criterion = Criterion::MinSeparation;
  std::string global = "crs2";  ///< crs2 | isres | direct (NLopt GN_CRS2_LM, GN_ISRES, GN_DIRECT_L)
  int global_evaluations = 48, local_evaluations = 16;  ///< local: LN_BOBYQA from the global optimum
};

struct CampaignSpec {
  std::string file, name;
  std::vector<std::string> scenario_files;
  std::vector<nlohmann::json> scenarios;  ///< as read, file names made absolute
  long samples_per_scenario = 0;
  std::uint64_t seed = 1;
  std::optional<double> duration_s;  ///< overrides every scenario's duration
  Uncertainties uncertainties;
  int kept_ring = 2;         ///< "kept": the estimate never beyond this ring after first reaching ring 1
  double confidence = 0.95;  ///< of the success rate's interval
  std::optional<double> min_success_rate, min_separation_m;  ///< required (the export gate)
  Criterion rank_by = Criterion::MinSeparation;  ///< the worst samples kept
  int worst_kept = 5;
  WorstCaseSearch search;
};

/// Reads and checks a campaign spec; throws DesignError naming the file and field.
CampaignSpec load_campaign_spec(const std::string& file);

/// The coordinates of the unit box, in order (names as in the results' columns).
std::vector<std::string> box_coordinates(const Uncertainties& u);

/// The physical value of each declared uncertainty at box point `u`, as named
/// parameters (docs/campaign.md): model_perturbation_bound, mass_scale, ...
std::vector<std::pair<std::string, double>> sample_parameters(const CampaignSpec& c, const std::vector<double>& u,
                                                              const nlohmann::json& scenario);

/// The concrete scenario (hfc.scenario/1, file names absolute) for scenario
/// `index` at box point `u`, with the noise seed and perturbation pattern seed
/// given; `followers` are the ids whose start moves.
nlohmann::json sample_scenario(const CampaignSpec& c, std::size_t index, const std::vector<double>& u, std::uint32_t noise_seed,
                               std::uint32_t pattern_seed, const std::vector<std::string>& followers, const std::string& label);

}  // namespace hfc::campaign
