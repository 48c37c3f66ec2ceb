#pragma once
// SupCon by the textbook iteration (Wonham): sweep for bad states, copy the
// kept product, remove what cannot reach a marked state, until nothing
// changes. The reference the library's worklist supcon must equal
// (tests/des/test_automaton.cpp) and its peer in bench_des.
#include <vector>

#include "synthesis/des/automaton.hpp"

namespace hfc::des::testing {

inline Automaton textbook_supcon(const Automaton& plant, const Automaton& spec) {
  const Product p = synchronous_product(plant, spec);
  std::vector<bool> keep(p.g.states(), true);
  for (bool changed = true; changed;) {
    changed = false;
    for (int s = 0; s < p.g.states(); ++s) {
      if (!keep[s]) continue;
      for (const auto& [e, to] : plant.out(p.pair_of[s].first)) {
        if (plant.event_info(e).controllable) continue;
        const auto n = p.g.next(s, p.from_a[e]);
        if (!n || !keep[*n]) {
          keep[s] = false, changed = true;
          break;
        }
      }
    }
    const auto co = coaccessible_states(restrict_to(p.g, keep));
    for (int s = 0, k = 0; s < p.g.states(); ++s) {
      if (!keep[s]) continue;
      if (!co[k++]) keep[s] = false, changed = true;
    }
  }
  return trim(restrict_to(p.g, keep));
}

}  // namespace hfc::des::testing
