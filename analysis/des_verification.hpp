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

}  // namespace hfc::des
