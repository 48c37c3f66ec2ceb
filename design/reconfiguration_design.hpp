#pragma once
// `hfc-design reconfigure SPEC [--out DIR] [--json]`: a shape switch for the
// followers of a flown formation (docs/des.md "Reconfiguration"), from a spec
// of schema hfc.reconfiguration_spec/1: the slot assignment and the steps
// (synthesis/formation/reconfiguration.hpp), their clearance decided twice
// (closed form and sampling, which must agree), and one mission per follower
// (hfc.mission/1) that flies them.
#include <limits>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "design/multi_follower_design.hpp"
#include "synthesis/formation/reconfiguration.hpp"

namespace hfc {

struct ReconfigurationSpec {
  std::string file;
  MultiFollowerSpec followers;  ///< its flight form: the gain set's shape, partition, separation, uncertainty, ids
  formation::FormationShape to;
  double at_s = 0;          ///< mission time of the first step
  double step_max_m = 0;    ///< the longest step a follower's slot may take
  double step_s = 0;        ///< time between steps (on ring 1: the least time between steps)
  /// When a follower takes its next step: on time (every step_s, all at once),
  /// or on ring 1 (after step_s *and* once its estimate is in ring 1 of
  /// the slot it leaves, enforced onboard: the mission's "until": "ring_1";
  /// followers may then fly different steps, and every two steps are judged).
  enum class Advance { OnTime, OnRing1 } advance = Advance::OnTime;
  /// > 0: break and re-form (around a declared obstacle, say): hold the new
  /// shape this long after its last step, then step back along the same paths
  /// to the gain set's slots. 0: stay in the new shape.
  double return_after_s = 0;
};
/// Throws DesignError naming the file and field.
ReconfigurationSpec load_reconfiguration_spec(const std::string& file);

struct ReconfigurationReport {
  ReconfigurationSpec spec;
  std::vector<Eigen::Vector2d> from, to;  ///< the old slots (gain-set order), the new shape's slots
  /// Every follower's slots stage by stage: stage 0 `from`, then each step's
  /// (plan.offsets), then with a return the same back to `from`.
  std::vector<std::vector<Eigen::Vector2d>> stages;
  /// Per stage, per follower: the outer radius of the outermost ring its
  /// start cells lie in (m). The region rule never lets a follower's
  /// supervisor move outwards (ring 1: C0 only; elsewhere C_r^- and the
  /// turn), so over a stage its estimate stays within this of the slot, in
  /// the abstraction's runs (what the obstacle certificate takes).
  std::vector<std::vector<double>> stage_reach_m;
  double clearance_m = 0;                 ///< separation + 2 (ring 1's radius + position uncertainty)
  formation::ReconfigurationPlan plan;
  double sampled_least_pair_m = 0, sampled_least_leader_m = 0;  ///< the second computation
  double largest_step_m = 0;                                    ///< of any follower, any step
  double horizon_need_m = 0;  ///< largest step + ring 1's radius + the start error: must stay inside the horizon
  std::vector<nlohmann::json> missions;  ///< one hfc.mission/1 per follower, slot order
  /// Each step judged as the followers' own supervisors fly it: every follower
  /// started anywhere within ring 1's radius + u of its previous slot, relative
  /// to its new one; do the own supervisors keep every interacting pair apart
  /// (des::own_supervisors_separate, Product and Independent, which must agree)?
  struct Step {
    int step = 0;  ///< 1-based; 0: the formation before the first move, from the scenario's starts
    bool separated = true;
    int pairs = 0, apart = 0;          ///< interacting pairs judged; pairs whose horizons are apart
    std::size_t product_states = 0;    ///< summed over the pairs (Product)
    std::string witness;               ///< the first unsafe cell pair ("" when separated)
  };
  std::vector<Step> step_verdicts;
  /// On ring 1 only: every interacting pair of followers at every two different
  /// stages (des::own_supervisors_separate_out_of_step, Product and
  /// Independent, which must agree).
  struct OutOfStep {
    bool judged = false;  ///< false on time (followers step at once)
    bool separated = true;
    int combinations = 0, apart = 0;  ///< pairs of followers x ordered pairs of different stages; of them apart
    std::size_t product_states = 0;   ///< summed over the interacting ones
    std::string witness;              ///< the first unsafe one ("" when separated)
  } out_of_step;
  /// Bounds on the time by which every follower has reached ring 1 of each
  /// step's slot (analysis/reach_time.hpp: the abstraction's runs, with the
  /// gain set's vertex table and supervisor): step 0 from the flight binding's
  /// starts, each later one from within ring 1 + u of the previous slot. On
  /// ring 1, when step 0's is at most at_s no follower can leave step 0 before
  /// the formation has formed, so step 0 enters the out-of-step judgement
  /// formed (as every later step), and the approach is step 0's own verdict. On
  /// time, when every step's is within its task, the steps' start assumption
  /// (ring 1 of the previous slot kept) is bounded rather than only measured.
  struct ReachBarrier {
    bool judged = false;
    double bound_s = std::numeric_limits<double>::infinity();  ///< step 0's
    std::string worst;     ///< the follower and start region step 0's bound comes from, or why there is none
    bool holds = false;    ///< bound_s <= at_s
    std::vector<double> stage_bound_s;  ///< per step (0 first)
    bool every_stage = false;           ///< every step's bound within its task (the last is held)
    std::string first_late;             ///< the first step whose bound exceeds its task, with both times
  } reach_barrier;
  bool certified = false;  ///< every step separated (and, on ring 1, every two steps)
};
/// Plans and checks (progress on stderr). Throws DesignError when no assignment keeps the
/// clearance, when a step would leave a follower outside its new partition's
/// horizon, or when two computations disagree (the distances; a step's
/// separation). Steps the own supervisors do not keep apart are a verdict
/// (certified false), not an error.
ReconfigurationReport run_reconfiguration_design(const ReconfigurationSpec& spec);

nlohmann::json to_json(const ReconfigurationReport& r);  ///< hfc.reconfiguration_plan/1 (docs/des.md)
std::string to_text(const ReconfigurationReport& r);
/// Writes DIR/<id>.json for every follower, or nothing: the first file that
/// cannot be written removes those written before it. Returns the paths.
std::vector<std::string> write_reconfiguration_missions(const ReconfigurationReport& r, const std::string& dir);

}  // namespace hfc
