#pragma once
// Finite automata G = (X, Sigma, alpha, X0, Xm) for discrete supervisory control
// (Section 4.4); their verification (controllability, nonblocking, language
// inclusion) is in analysis/des_verification.hpp. events controllable or not (all observable), several initial
// states, marked states, a deterministic partial transition function kept in a
// hash map. Costs: lookups O(1) expected; every operation below is linear in
// the states and transitions it visits (products: in the reachable product).
#include <cstddef>
#include <cstdint>
#include <optional>
#include <string>
#include <unordered_map>
#include <vector>

namespace hfc::des {

struct EventInfo {
  std::string name;
  bool controllable = true;
};

class Automaton {
 public:
  /// Adds a state; throws std::invalid_argument if the name is taken.
  int add_state(const std::string& name, bool initial = false, bool marked = false);
  /// Adds an event; throws std::invalid_argument if the name is taken.
  int add_event(const std::string& name, bool controllable);
  /// alpha(from, event) = to; throws std::invalid_argument on an unknown index
  /// or if alpha(from, event) is already defined differently (nondeterminism).
  void add_transition(int from, int event, int to);

  std::optional<int> next(int state, int event) const;
  std::optional<int> state(const std::string& name) const;
  std::optional<int> event(const std::string& name) const;

  int states() const { return static_cast<int>(state_names_.size()); }
  int events() const { return static_cast<int>(events_.size()); }
  std::size_t transitions() const { return transitions_; }
  const std::string& state_name(int x) const { return state_names_[x]; }
  const EventInfo& event_info(int e) const { return events_[e]; }
  bool initial(int x) const { return initial_[x]; }
  bool marked(int x) const { return marked_[x]; }
  void set_marked(int x, bool m) { marked_[x] = m; }
  /// (event, target) pairs leaving x, in insertion order.
  const std::vector<std::pair<int, int>>& out(int x) const { return out_[x]; }

 private:
  std::vector<std::string> state_names_;
  std::vector<bool> initial_, marked_;
  std::vector<EventInfo> events_;
  std::unordered_map<std::string, int> state_index_, event_index_;
  // alpha as each state's (event, next) list, searched linearly: a state has
  // few events (tens), and a hash map of every transition was, after the
  // copies in supcon, the largest cost of building the four-follower wedge's
  // pair supervisors (docs/benchmarks.md "Many followers").
  std::vector<std::vector<std::pair<int, int>>> out_;
  std::size_t transitions_ = 0;
};

/// States reachable from an initial state / from which a marked state is reachable. O(|X| + |delta|).
std::vector<bool> accessible_states(const Automaton& g);
std::vector<bool> coaccessible_states(const Automaton& g);
/// The sub-automaton on the states kept (same events, names kept).
Automaton restrict_to(const Automaton& g, const std::vector<bool>& keep);
Automaton trim(const Automaton& g);

/// Parallel composition (Definition 7): shared events (by name) synchronise,
/// private ones interleave; initial pairs from the coupling relation Upsilon
/// (all pairs of initial states if it is empty); marked = both marked. Only
/// the reachable product is built. Throws if an event's controllability differs.
Automaton parallel(const Automaton& a, const Automaton& b,
                   const std::vector<std::pair<int, int>>& coupling = {});

/// The reachable synchronous product over the union alphabet (what parallel
/// returns), with each product state's pair and the map from a's events to the
/// product's: the shared machinery of composition, verification and SupCon.
struct Product {
  Automaton g;
  std::vector<std::pair<int, int>> pair_of;  ///< product state -> (state of a, state of b)
  std::vector<int> from_a;                   ///< a's event index -> product event index
};
/// Throws std::length_error once the product would exceed max_states states.
Product synchronous_product(const Automaton& a, const Automaton& b, const std::vector<std::pair<int, int>>& coupling = {},
                            std::size_t max_states = SIZE_MAX);

/// A trim automaton for the supremal controllable nonblocking sublanguage of
/// L_m(plant || spec) (SupCon, by the standard fixpoint on the product): each
/// round is linear in the product, and there are at most as many rounds as
/// states removed (two to four on the thesis's cases).
Automaton supcon(const Automaton& plant, const Automaton& spec, const std::vector<std::pair<int, int>>& coupling = {});

/// g with every state and event name prefixed (controllability kept): one
/// vehicle's copy of a model, so that copies share no event.
Automaton with_prefix(const Automaton& g, const std::string& prefix);

/// The natural projection P onto the events `kept` (indexed as g's; size
/// checked): the subset construction over the erased events, one initial state
/// (the closure of g's initial ones), generating P(L(g)) and marking P(L_m(g)).
/// States are named "P<k>". Worst case exponential in g's states; when P has
/// the observer property, no larger than g (Wong, 1998).
struct Projection {
  Automaton g;
  std::vector<std::vector<int>> subset;  ///< projected state -> the states of g it stands for (sorted)
  /// With from_every_state: g's state x -> the projected state of x's closure
  /// (not initial unless reached from the initial one); else empty.
  std::vector<int> of_state;
};
/// Throws std::length_error once the subsets hold more than max_elements states in all.
Projection natural_projection(const Automaton& g, const std::vector<bool>& kept, bool from_every_state = false,
                              std::size_t max_elements = SIZE_MAX);

/// Moore's partition refinement on a deterministic g: states with the same
/// marked future language get the same class; states with an empty future get
/// -1 (a transition into one counts as absent). O(rounds x transitions).
std::vector<int> marked_future_classes(const Automaton& g);
/// The minimal trim automaton with g's marked language, for g with exactly
/// one initial state (checked; std::invalid_argument otherwise). States "M<k>".
Automaton minimise(const Automaton& g);

}  // namespace hfc::des
