#include "analysis/des_verification.hpp"

#include <algorithm>
#include <deque>
#include <unordered_map>

namespace hfc::des {

bool is_nonblocking(const Automaton& g) {
  const auto a = accessible_states(g), c = coaccessible_states(g);
  for (int x = 0; x < g.states(); ++x)
    if (a[x] && !c[x]) return false;
  return true;
}

ControllabilityVerdict check_controllability(const Automaton& plant, const Automaton& spec,
                                             const std::vector<std::pair<int, int>>& coupling) {
  const Product p = synchronous_product(plant, spec, coupling);
  ControllabilityVerdict v;
  for (int s = 0; s < p.g.states(); ++s) {
    const auto [x, y] = p.pair_of[s];
    for (const auto& [e, to] : plant.out(x)) {
      if (plant.event_info(e).controllable) continue;
      if (!p.g.next(s, p.from_a[e])) {
        v.controllable = false;
        v.violations.push_back("state (plant \"" + plant.state_name(x) + "\", spec \"" + spec.state_name(y) +
                               "\"): uncontrollable event \"" + plant.event_info(e).name +
                               "\" is possible in the plant but disabled by the specification");
      }
    }
  }
  return v;
}

bool language_included(const Automaton& a, const Automaton& b, bool marked) {
  // Follow a together with the set of states b can be in (subset construction
  // on b, so several initial states in b are handled exactly).
  std::vector<int> e_in_b(a.events(), -1);
  for (int e = 0; e < a.events(); ++e)
    if (const auto eb = b.event(a.event_info(e).name)) e_in_b[e] = *eb;
  std::vector<int> b0;
  for (int y = 0; y < b.states(); ++y)
    if (b.initial(y)) b0.push_back(y);
  std::unordered_map<std::string, bool> seen;
  std::deque<std::pair<int, std::vector<int>>> q;
  for (int x = 0; x < a.states(); ++x)
    if (a.initial(x)) {
      if (b0.empty()) return false;
      q.emplace_back(x, b0);
    }
  while (!q.empty()) {
    auto [x, ys] = std::move(q.front());
    q.pop_front();
    std::string k = std::to_string(x);
    for (int y : ys) k += "," + std::to_string(y);
    if (!seen.emplace(k, true).second) continue;
    if (marked && a.marked(x)) {
      bool any = false;
      for (int y : ys) any = any || b.marked(y);
      if (!any) return false;
    }
    for (const auto& [e, nx] : a.out(x)) {
      if (e_in_b[e] < 0) return false;
      std::vector<int> next;
      for (int y : ys)
        if (const auto ny = b.next(y, e_in_b[e])) next.push_back(*ny);
      std::sort(next.begin(), next.end());
      next.erase(std::unique(next.begin(), next.end()), next.end());
      if (next.empty()) return false;
      q.emplace_back(nx, std::move(next));
    }
  }
  return true;
}

bool language_equal(const Automaton& a, const Automaton& b, bool marked) {
  return language_included(a, b, marked) && language_included(b, a, marked);
}

}  // namespace hfc::des
