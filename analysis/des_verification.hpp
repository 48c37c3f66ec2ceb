#pragma once
// Verification of discrete-event systems (Section 4.4.2): nonblocking,
// controllability of a specification with respect to a plant, and language
// inclusion and equality. Linear in the (reachable product's) states and
// transitions, except language inclusion, which runs a subset construction on
// its right-hand automaton.
#include <string>
#include <utility>
#include <vector>

#include "synthesis/des/automaton.hpp"
#include "synthesis/des/multi_follower.hpp"

namespace hfc::des {

/// Every reachable state can reach a marked state.
bool is_nonblocking(const Automaton& g);

struct ControllabilityVerdict {
  bool controllable = true;
  /// "state (plant x, spec y): uncontrollable event e is possible in the plant but disabled"
  std::vector<std::string> violations;
};
/// Is L(spec) controllable w.r.t. L(plant)? Events are matched by name.
ControllabilityVerdict check_controllability(const Automaton& plant, const Automaton& spec,
                                             const std::vector<std::pair<int, int>>& coupling = {});

/// L(a) subset of L(b) (generated languages from the initial states, events
/// matched by name; several initial states in b handled exactly). With
/// `marked`, L_m too.
bool language_included(const Automaton& a, const Automaton& b, bool marked = false);
bool language_equal(const Automaton& a, const Automaton& b, bool marked = false);

/// Has the natural projection P onto `kept` (indexed as g's events; size
/// checked) the observer property for L_m(g) (Wong & Wonham 1996): whenever
/// P(s)t is in P(L_m(g)) for s in L(g), some su in L_m(g) has P(su) = P(s)t?
/// Checked on the subset construction: every state x of every reachable
/// projected state q has the same projected marked future as q. Precondition:
/// g nonblocking (checked; std::invalid_argument), so that L(g) is the
/// closure of L_m(g).
/// Throws std::length_error past max_elements (natural_projection's budget).
bool is_observer(const Automaton& g, const std::vector<bool>& kept, std::size_t max_elements = SIZE_MAX);

/// Local modular supervisors are nonconflicting when their synchronous product
/// is nonblocking (Queiroz & Cury 2000); then it is the monolithic supervisor.
struct NonconflictVerdict {
  bool proved = false;          ///< false: the state budget ran out first; no verdict
  bool nonconflicting = false;  ///< meaningful only when proved
  std::string reason;           ///< how it was decided, or why not
  std::size_t largest_states = 0;  ///< the largest automaton built on the way
  int compositions = 0, abstractions = 0;
};
/// In which order components are composed: the pair with the smallest product
/// first, or each component with the next one that shares an event with it.
/// Two orders give two independent computations of one verdict.
enum class CompositionOrder { SmallestProductFirst, InOrder };

/// Is the synchronous product of the trimmed components nonblocking? Decided
/// compositionally, never building the product when it need not: components
/// sharing events are composed two at a time; a nonblocking composite is
/// replaced by the minimal automaton of its natural projection onto the events
/// other components still use, when that projection is an L_m-observer (then
/// composite and abstraction conflict with the rest alike: Pena, Cury &
/// Lafortune, IEEE TAC 2009), and by its own minimal automaton otherwise. A
/// blocking composite ends abstraction, and the rest is composed exactly.
/// Any automaton over `state_budget` states ends the search unproved; an
/// observer test whose subsets would hold more than 20 x `state_budget` states
/// counts as failed (no abstraction: sound, only larger).
NonconflictVerdict verify_nonconflict(std::vector<Automaton> components, std::size_t state_budget,
                                      CompositionOrder order = CompositionOrder::SmallestProductFirst);

/// Nonconflict of supervisors synthesised with the Priority policy, from local
/// checks only (each at most one follower and its higher-priority neighbours):
///  (a) every S_k is nonblocking;
///  (b) every S_kl (k < l) enables every event of follower k that S_k enables
///      (the pair never restricts the follower with way);
///  (c) for every follower l, in the product of S_l with each S_kl and S_k of its
///      higher-priority neighbours k, every reachable state in which each such
///      S_k is marked reaches, by follower l's events alone, a state in which
///      S_l and each S_kl are marked.
/// Then from any reachable state of the whole product, followers 1, 2, ..., N
/// in turn reach their marked states while the others wait (docs/des.md,
/// "Many followers"), so the product is nonblocking. Sufficient, not necessary:
/// a failed check leaves the verdict unproved, with the check named.
NonconflictVerdict priority_nonconflict(const LocalModularSupervisors& s, std::size_t state_budget);

/// A second computation for priority_nonconflict's verdict, on the whole
/// product explored on the fly (never built): `walks` seeded random walks of up
/// to `max_steps` events from the start, each followed by the certificate's
/// strategy (followers 1..N in turn move alone, breadth first over their own
/// events, until their own and their pairs-with-way components are marked).
/// Passes when every walk ends with every component marked.
struct StrategyReplay {
  bool passed = false;
  int walks = 0;
  std::string failure;  ///< the walk and follower that could not finish
};
StrategyReplay replay_priority_strategy(const LocalModularSupervisors& s, int walks, int max_steps, unsigned seed);

/// Whether the followers' own supervisors S_k alone (no pair supervisor onboard,
/// no follower-to-follower link) keep every interacting pair of `s` out of
/// Safe_kl's unsafe cells when follower k starts in any region of
/// starts[k - 1] (a set: where the follower's estimate may place it): no state
/// of S_k || S_l reachable from those starts has the two in a cell pair closer
/// than the separation plus both uncertainties. Two computations:
///  - Product: the reachable synchronous product of the two started supervisors,
///    each of its states judged;
///  - Independent: each follower's reachable states alone, the union of their
///    cells, every cell pair judged. Exact because two followers share no event
///    (checked: std::logic_error otherwise), so the reachable product is the
///    Cartesian product of the two reachable sets.
enum class SeparationMethod { Product, Independent };
struct OwnSeparationVerdict {
  bool separated = true;
  struct Pair {
    int k = 0, l = 0;
    std::size_t states = 0;  ///< product states (Product) or the two sets' sizes multiplied (Independent)
    bool separated = true;
    std::string witness;     ///< the first unsafe cell pair found ("R(2,3) of follower 1 and R(2,9) of follower 3")
  };
  std::vector<Pair> pairs;  ///< every interacting pair of s, in its order
  /// Followers whose own supervisor does not take them from some region of
  /// their start set (then nothing is separated).
  std::vector<int> refused_starts;
};
/// std::invalid_argument when `starts` has not one non-empty set per follower.
OwnSeparationVerdict own_supervisors_separate(const MultiFollowerProblem& p, const LocalModularSupervisors& s,
                                              const std::vector<std::vector<formation::CellIndex>>& starts, SeparationMethod method);

/// The same for followers out of step: a reconfiguration flown on ring 1
/// (docs/des.md "Reconfiguration") lets each follower take its next step once
/// its estimate is in ring 1, so two followers may fly different stages.
/// Stage s (0 = the formation before the first move) is `stages[s]` (its
/// offsets the stage's slots; partition, separation, uncertainty and
/// resolution those of stage 0, checked), `own[s]` = own_supervisors of it,
/// `starts[s]` its start sets. Judges every pair of followers k < l with k at
/// stage a and l at stage b, for every a != b, unless their slots' horizons
/// are apart, by Product or Independent as above (a == b is
/// own_supervisors_separate's). std::invalid_argument naming the stage when
/// the sizes or the problems disagree. `threads` (0: the machine's cores)
/// judge the combinations side by side; the verdict is the same for any
/// number (each combination is judged alone and kept in its place).
struct OutOfStepVerdict {
  bool separated = true;
  struct Pair {
    int k = 0, l = 0;              ///< followers, 1-based, k < l
    int stage_k = 0, stage_l = 0;  ///< the stages they fly, different
    std::size_t states = 0;
    bool separated = true;
    std::string witness;
  };
  std::vector<Pair> pairs;  ///< every interacting combination, ordered by (k, l, stage_k, stage_l)
  int apart = 0;            ///< combinations whose horizons are apart
  std::vector<std::pair<int, int>> refused_starts;  ///< (stage, follower) whose supervisor refuses a start region
};
OutOfStepVerdict own_supervisors_separate_out_of_step(const std::vector<MultiFollowerProblem>& stages,
                                                      const std::vector<LocalModularSupervisors>& own,
                                                      const std::vector<std::vector<std::vector<formation::CellIndex>>>& starts,
                                                      SeparationMethod method, int threads = 0);

}  // namespace hfc::des
