#pragma once
// `hfc-design followers SPEC`: the supervisors of N followers around one
// leader (docs/des.md, "Many followers"), from a spec of schema
// hfc.multi_follower_spec/1, with their nonconflict decided by two
// computations that must agree.
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "analysis/des_verification.hpp"
#include "synthesis/des/multi_follower.hpp"
#include "synthesis/formation/formation_shape.hpp"

namespace hfc {

/// A spec's "flight" form: the problem derived from the gain-set spec a
/// formation flies and the scenario it flies (docs/des.md "Many followers").
struct FlightBinding {
  std::string gain_set_spec, scenario;
  std::vector<std::string> ids;                 ///< the followers in slot order (the gain-set spec's)
  /// interface.references "chain": follower k + 1 flies relative to follower
  /// k (reference[k] = k, 1-based; 0 = the leader). Then each start is taken
  /// relative to where its reference's start puts its slot, and the pairs are
  /// judged along the chain (MultiFollowerReport::chain), not by the DES.
  bool chain = false;
  std::vector<int> reference;
  /// A chain: how stale a reference's position may be when its follower
  /// reads it (its own estimate's sensor delay, the playout's, and a period
  /// for the order of the ticks: 2 x sensor delay + 3 periods, s), and the
  /// leader's fastest coordination speed: a reference k deep moves up to that
  /// plus k x v_max (m/s) meanwhile, which no common frame cancels.
  double reference_lag_s = 0, leader_speed_m_s = 0;
  std::vector<Eigen::Vector2d> start_from_slot;  ///< each follower's true start relative to its slot (m)
  /// Every region the follower's estimate may place it in at the start: the
  /// cells within start_error_m of its true start (its own and the leader's
  /// GPS errors, `sigmas` deviations; the common error cancels).
  std::vector<std::vector<formation::CellIndex>> starts;
  double start_error_m = 0;  ///< 2 sigmas gps_own_sigma: sqrt(2) per axis for two receivers, sqrt(2) for the plane
  // The position uncertainty u = sigmas sqrt(2) gps_own_sigma + detection band + v_max (tau_d + sensor delay), m:
  double sigmas = 3, gps_own_sigma_m = 0, detection_band_m = 0, v_max_m_s = 0, tau_d_s = 0, sensor_delay_s = 0;
};

struct MultiFollowerSpec {
  std::string file;
  formation::FormationShape shape;
  des::MultiFollowerProblem problem;
  std::optional<FlightBinding> flight;
  std::size_t state_budget = 1'000'000;
  int replay_walks = 20;  ///< random walks of the priority strategy's replay
};
/// Throws DesignError naming the file and field.
MultiFollowerSpec load_multi_follower_spec(const std::string& file);

struct MultiFollowerReport {
  MultiFollowerSpec spec;
  des::LocalModularSupervisors supervisors;
  des::NonconflictVerdict verdict;  ///< the first computation
  std::string second_method;        ///< what confirmed it
  std::string second_result;
  /// With a flight binding: do the followers' own supervisors keep every pair
  /// separated from the scenario's starts? (Product, then Independent: equal or refused.)
  std::optional<des::OwnSeparationVerdict> own_separation;
  /// With a flight binding: per interacting pair (own_separation's order), the
  /// flyable pair supervisor (synthesis/des/forced_pair_supervisor.hpp) under
  /// the thesis's turn rule, which must agree with own_separation (a third
  /// computation), and under the free turn (what a pair supervisor flown with a
  /// follower-to-follower link could add).
  struct FlyablePair {
    int k = 0, l = 0;
    bool certified_on_alarm = false, certified_free_turn = false;
    std::size_t arena_states = 0, choice_states = 0;  ///< the free turn's
    bool own_state_policy = false;  ///< free turn: a policy of l's own state found (no link needed)
  };
  std::vector<FlyablePair> flyable_pairs;
  /// With a chain (FlightBinding::chain): every pair of followers, judged by
  /// their horizons along the chain. Follower a's position is the leader's
  /// plus the offsets and deviations of every follower from a up its chain,
  /// so two followers' positions differ by their slots' difference and the
  /// deviations of the followers on one chain and not the other (`deviating`),
  /// each within its horizon R plus the position uncertainty u plus how far
  /// its reference moves in FlightBinding::reference_lag_s: the pair is
  /// apart when |slot_a - slot_b| - sum (R + u + lag) >= the separation. A pair not
  /// apart is not judged further (the cells of several followers add up) and
  /// the command refuses.
  struct ChainPair {
    int a = 0, b = 0;
    std::vector<int> deviating;
    double slots_apart_m = 0, clearance_m = 0;
    bool apart = false;
  };
  std::vector<ChainPair> chain;
  bool chain_separate = false;
  /// With a flight binding only: why the pair supervisors' nonconflict was not
  /// proved ("" when it was). They are not flown, so this is reported, not an
  /// error; without a flight binding it is the command's error.
  std::string pair_supervisors_undecided;
};
/// Synthesises and decides nonconflict; with a flight binding, whether the own
/// supervisors alone separate the scenario's starts. Throws DesignError when
/// two computations disagree, and, without a flight binding, when the
/// supervisors are not proved nonconflicting (nothing is then printed as a
/// verdict). Own supervisors that do not separate
/// the starts are a verdict (own_separation->separated false), not an error.
MultiFollowerReport run_multi_follower_design(const MultiFollowerSpec& spec);

nlohmann::json to_json(const MultiFollowerReport& r);  ///< hfc.multi_follower_verdict/1 (docs/des.md)
std::string to_text(const MultiFollowerReport& r);

}  // namespace hfc
