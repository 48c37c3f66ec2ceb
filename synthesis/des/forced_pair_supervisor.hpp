#pragma once
// The pair supervisor a formation can fly (issue 18). SupCon's pair
// supervisors (multi_follower.hpp) restrict follower l by disabling its
// command, which leaves l in a region with nothing to fly: onboard there is no
// "wait" outside ring 1 (without a command the previous field keeps flying,
// flight/formation_interface.cpp), and the starts are where the followers
// are, not a choice. Here both are the flight's:
//  - follower l's commands are forcible: in a region state l must issue one
//    of the commands its specification allows there (the game is lost in a
//    region where every such command leads out of the good states);
//  - the start events are uncontrollable (the start sets are given);
//  - follower k (the one with way) flies its own supervisor S_k, every event
//    uncontrollable for l.
// The good states are the greatest set that is safe (no unsafe cell pair,
// multi_follower.hpp's Safe_kl), closed under uncontrollable events,
// coaccessible, and in which every region state of l has a command into it.
//
// With the thesis's alarm memory (TurnRule::OnAlarm: the turn only after the
// leader alarm C, and then only the turn) l has exactly one command in every
// region, so the forced pair supervisor can decide nothing onboard: it is
// certified exactly when the own supervisors keep the pair apart
// (analysis/des_verification.hpp, own_supervisors_separate; property-tested).
// TurnRule::Free keeps "after C only the turn" (the leader's collision
// avoidance) and lets l turn without the alarm too, so that it may step aside
// for k; then the decision may depend on k's state (a follower-to-follower
// link), unless a policy of l's own supervisor state alone keeps every
// reachable state good (`own_state_policy`).
#include <cstddef>
#include <string>
#include <vector>

#include "synthesis/des/automaton.hpp"
#include "synthesis/des/multi_follower.hpp"

namespace hfc::des {

enum class TurnRule {
  OnAlarm,  ///< the thesis's K_C (Section 4.4.2): C_theta^+ only after the alarm C, and then only it
  Free      ///< C_theta^+ also without the alarm; after C still only C_theta^+
};

/// Follower `prefix`'s specification under `rule`: the region rule, then
/// OnAlarm's memory or Free's (after C only the turn).
Automaton follower_specification(const CellGraph& g, const std::string& prefix, TurnRule rule);

struct ForcedPairSupervisor {
  int k = 0, l = 0;  ///< k has way (k < l), 1-based
  /// The arena's good states: S_k (started, all its events uncontrollable) ||
  /// G_l || K_l (started, starts uncontrollable), l's commands into bad states removed.
  Automaton supervisor;
  /// Every start pair of the two start sets leads to a good state.
  bool certified = false;
  /// When not certified: the first start pair the supervisor cannot keep
  /// ("R(2,3) of follower 1 with R(2,9) of follower 3"), or why none is reached.
  std::string witness;
  std::size_t arena_states = 0, good_states = 0;
  /// Good states in which l has more than one command into the good states.
  std::size_t choice_states = 0;
  /// A command for each of l's own (G_l || K_l) states with which every state
  /// reachable in the arena is good: l flies it without knowing k's state.
  /// own_state_policy[b] = l's event index in `supervisor`, -1 where l issues
  /// none or the state is not reached. Empty when none was found (the search
  /// is sufficient, not complete: it starts from the thesis's preference
  /// (C0, C_r^-, C_theta^+ after the alarm) and moves a state's choice only
  /// to a command good in every reachable arena state of it).
  std::vector<int> own_state_policy;
  /// l's own automaton G_l || K_l (started), on whose states own_state_policy is indexed.
  Automaton follower_own;
};

/// Throws std::invalid_argument naming the field: p invalid, k or l not a
/// follower of p (k < l), a start set empty or naming a cell outside the
/// partition; std::length_error once the arena exceeds max_states.
ForcedPairSupervisor forced_pair_supervisor(const MultiFollowerProblem& p, const Automaton& s_k, int k, int l,
                                            const std::vector<formation::CellIndex>& starts_k,
                                            const std::vector<formation::CellIndex>& starts_l, TurnRule rule,
                                            std::size_t max_states = 10'000'000);

}  // namespace hfc::des
