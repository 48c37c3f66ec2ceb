#include "synthesis/des/decision_table.hpp"

#include <stdexcept>

namespace hfc::des {

DecisionTable decision_table(const Automaton& g) {
  DecisionTable t;
  t.states = g.states();
  t.events = g.events();
  t.next.assign(static_cast<std::size_t>(t.states) * t.events, -1);
  t.command.assign(t.states, -1);
  for (int e = 0; e < g.events(); ++e) {
    t.event_names.push_back(g.event_info(e).name);
    t.controllable.push_back(g.event_info(e).controllable);
  }
  for (int x = 0; x < g.states(); ++x) {
    t.state_names.push_back(g.state_name(x));
    if (g.initial(x)) t.initial.push_back(x);
    for (const auto& [e, y] : g.out(x)) {
      t.next[static_cast<std::size_t>(x) * t.events + e] = y;
      if (!g.event_info(e).controllable) continue;
      if (t.command[x] >= 0 && t.command[x] != e)
        throw std::invalid_argument("decision table: state \"" + g.state_name(x) + "\" enables both \"" +
                                    g.event_info(t.command[x]).name + "\" and \"" + g.event_info(e).name + "\"");
      t.command[x] = e;
    }
  }
  return t;
}

}  // namespace hfc::des
