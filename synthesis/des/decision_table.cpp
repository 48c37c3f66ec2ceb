#include "synthesis/des/decision_table.hpp"

#include <algorithm>
#include <stdexcept>

namespace hfc::des {

DecisionTable decision_table(const Automaton& g) {
  DecisionTable t;
  t.states = g.states();
  t.events = g.events();
  t.command.assign(t.states, -1);
  t.offset.reserve(t.states + 1);
  t.offset.push_back(0);
  for (int e = 0; e < g.events(); ++e) {
    t.event_names.push_back(g.event_info(e).name);
    t.controllable.push_back(g.event_info(e).controllable);
  }
  for (int x = 0; x < g.states(); ++x) {
    t.state_names.push_back(g.state_name(x));
    if (g.initial(x)) t.initial.push_back(x);
    std::vector<std::pair<int, int>> out = g.out(x);
    std::sort(out.begin(), out.end());  // deterministic automata: one successor per event
    for (const auto& [e, y] : out) {
      t.edge_event.push_back(e);
      t.edge_next.push_back(y);
      if (!g.event_info(e).controllable) continue;
      if (t.command[x] >= 0 && t.command[x] != e)
        throw std::invalid_argument("decision table: state \"" + g.state_name(x) + "\" enables both \"" +
                                    g.event_info(t.command[x]).name + "\" and \"" + g.event_info(e).name + "\"");
      t.command[x] = e;
    }
    t.offset.push_back(static_cast<int>(t.edge_event.size()));
  }
  return t;
}

}  // namespace hfc::des
