#include "synthesis/des/forced_pair_supervisor.hpp"

#include <algorithm>
#include <deque>
#include <stdexcept>

#include "synthesis/des/formation_supervisors.hpp"

namespace hfc::des {

namespace {

// K_C with the turn also allowed while calm (it leaves the memory calm).
Automaton free_turn_memory(const CellGraph& g) {
  const Automaton m = alarm_memory_specification(g);
  Automaton r;
  for (int e = 0; e < m.events(); ++e) r.add_event(m.event_info(e).name, m.event_info(e).controllable);
  for (int x = 0; x < m.states(); ++x) r.add_state(m.state_name(x), m.initial(x), m.marked(x));
  for (int x = 0; x < m.states(); ++x)
    for (const auto& [e, y] : m.out(x)) r.add_transition(x, e, y);
  const int calm = *r.state("K_C:calm");
  r.add_transition(calm, *r.event("Ctheta+"), calm);
  return r;
}

// g with every event uncontrollable except the controllable ones `keep` accepts.
template <class Keep>
Automaton with_controllable(const Automaton& g, Keep keep) {
  Automaton r;
  for (int e = 0; e < g.events(); ++e) r.add_event(g.event_info(e).name, g.event_info(e).controllable && keep(g.event_info(e).name));
  for (int x = 0; x < g.states(); ++x) r.add_state(g.state_name(x), g.initial(x), g.marked(x));
  for (int x = 0; x < g.states(); ++x)
    for (const auto& [e, y] : g.out(x)) r.add_transition(x, e, y);
  return r;
}

bool is_start_event(const std::string& name) { return name.find(":start>") != std::string::npos; }

void check_starts(const formation::PolarPartition& part, const std::vector<formation::CellIndex>& starts, const std::string& field) {
  if (starts.empty()) throw std::invalid_argument(field + ": no start region");
  for (const auto& c : starts)
    if (c.ring < 1 || c.ring > part.rings() || c.sector < 1 || c.sector > part.sectors())
      throw std::invalid_argument(field + ": " + region_name(c) + " is outside the partition");
}

// The thesis's preference among l's commands in a state of its own automaton:
// what S_F || S_C would issue (C0 in ring 1, C_theta^+ after the alarm, else C_r^-).
int preferred_rank(const std::string& command_name) {
  const std::string label = command_name.substr(command_name.find(':') + 1);
  if (label == "C0") return 0;
  if (label == "Cr-") return 1;
  if (label == "Ctheta+") return 2;
  return 3;
}

}  // namespace

Automaton follower_specification(const CellGraph& g, const std::string& prefix, TurnRule rule) {
  if (rule == TurnRule::OnAlarm) return follower_specification(g, prefix, true);
  return parallel(follower_specification(g, prefix, false), with_prefix(free_turn_memory(g), prefix));
}

ForcedPairSupervisor forced_pair_supervisor(const MultiFollowerProblem& p, const Automaton& s_k, int k, int l,
                                            const std::vector<formation::CellIndex>& starts_k,
                                            const std::vector<formation::CellIndex>& starts_l, TurnRule rule, std::size_t max_states) {
  validate(p);
  const int n_followers = static_cast<int>(p.offsets.size());
  if (k < 1 || l <= k || l > n_followers)
    throw std::invalid_argument("forced_pair_supervisor: followers " + std::to_string(k) + " and " + std::to_string(l) + " of " +
                                std::to_string(n_followers) + " (k < l expected)");
  check_starts(p.partition, starts_k, "starts of follower " + std::to_string(k));
  check_starts(p.partition, starts_l, "starts of follower " + std::to_string(l));
  const CellGraph g = cell_graph(p.partition);
  const std::string pre_k = follower_prefix(k), pre_l = follower_prefix(l);
  bool is_k = false;
  for (int x = 0; x < s_k.states(); ++x) is_k = is_k || (s_k.initial(x) && s_k.state_name(x).rfind(pre_k + "start", 0) == 0);
  if (!is_k)
    throw std::invalid_argument("s_k: not follower " + std::to_string(k) + "'s supervisor (no state " + pre_k + "start)");

  ForcedPairSupervisor r;
  r.k = k, r.l = l;
  // Follower k as l sees it: its own closed loop from its start set, nothing of it controllable.
  const Automaton a = with_controllable(started_in(s_k, k, starts_k), [](const std::string&) { return false; });
  // Follower l: plant and specification, from its start set, which is given.
  r.follower_own = with_controllable(started_in(parallel(follower_plant(g, pre_l), follower_specification(g, pre_l, rule)), l, starts_l),
                                     [](const std::string& name) { return !is_start_event(name); });
  const Automaton& b = r.follower_own;
  const Product arena = synchronous_product(a, b, {}, max_states);
  const Automaton& x = arena.g;
  r.arena_states = static_cast<std::size_t>(x.states());

  const std::vector<std::vector<int>> occ_a = follower_occupancy(p, a, k), occ_b = follower_occupancy(p, b, l);
  const std::vector<char> unsafe = unsafe_cell_pairs(p, k, l);
  const std::size_t n_cells = static_cast<std::size_t>(p.partition.cell_count());
  // l must command in a region state of its plant (its name "f<l>:R(..)|...").
  std::vector<char> b_commands(static_cast<std::size_t>(b.states()));
  for (int y = 0; y < b.states(); ++y) b_commands[static_cast<std::size_t>(y)] = b.state_name(y).rfind(pre_l + "R(", 0) == 0;

  const std::size_t n = static_cast<std::size_t>(x.states());
  std::vector<char> good(n, 1);
  for (std::size_t s = 0; s < n; ++s) {
    const auto [ia, ib] = arena.pair_of[s];
    for (int i : occ_a[static_cast<std::size_t>(ia)])
      for (int j : occ_b[static_cast<std::size_t>(ib)])
        if (unsafe[static_cast<std::size_t>(i) * n_cells + static_cast<std::size_t>(j)]) good[s] = 0;
  }
  std::vector<std::vector<int>> in(n);  // predecessors, for the coaccessibility pass
  for (std::size_t s = 0; s < n; ++s)
    for (const auto& [e, t] : x.out(static_cast<int>(s))) in[static_cast<std::size_t>(t)].push_back(static_cast<int>(s));
  // Greatest fixpoint; each round removes at least one state or stops.
  for (bool changed = true; changed;) {
    changed = false;
    for (std::size_t s = 0; s < n; ++s) {
      if (!good[s]) continue;
      bool ok = true, commanded = false;
      for (const auto& [e, t] : x.out(static_cast<int>(s))) {
        if (!x.event_info(e).controllable) ok = ok && good[static_cast<std::size_t>(t)];
        else commanded = commanded || good[static_cast<std::size_t>(t)];
      }
      if (b_commands[static_cast<std::size_t>(arena.pair_of[s].second)] && !commanded) ok = false;
      if (!ok) good[s] = 0, changed = true;
    }
    std::vector<char> coaccessible(n, 0);
    std::deque<int> queue;
    for (std::size_t s = 0; s < n; ++s)
      if (good[s] && x.marked(static_cast<int>(s))) coaccessible[s] = 1, queue.push_back(static_cast<int>(s));
    while (!queue.empty()) {
      const int t = queue.front();
      queue.pop_front();
      for (int s : in[static_cast<std::size_t>(t)])
        if (good[static_cast<std::size_t>(s)] && !coaccessible[static_cast<std::size_t>(s)]) coaccessible[static_cast<std::size_t>(s)] = 1, queue.push_back(s);
    }
    for (std::size_t s = 0; s < n; ++s)
      if (good[s] && !coaccessible[s]) good[s] = 0, changed = true;
  }
  std::vector<bool> keep(n);
  for (std::size_t s = 0; s < n; ++s) {
    keep[s] = good[s] != 0;
    r.good_states += good[s] != 0;
    int commands = 0;
    for (const auto& [e, t] : x.out(static_cast<int>(s))) commands += x.event_info(e).controllable && good[static_cast<std::size_t>(t)];
    r.choice_states += good[s] && commands > 1;
  }
  r.supervisor = restrict_to(x, keep);

  // Certified when the arena's start state is good (its successors are the uncontrollable starts).
  int x0 = 0;
  while (x0 < x.states() && !x.initial(x0)) ++x0;
  r.certified = x0 < x.states() && good[static_cast<std::size_t>(x0)];
  if (!r.certified && x0 < x.states()) {
    for (const auto& [ek, y] : x.out(x0)) {
      if (x.event_info(ek).name.rfind(pre_k, 0) != 0) continue;
      for (const auto& [el, z] : x.out(y)) {
        if (x.event_info(el).name.rfind(pre_l, 0) != 0 || good[static_cast<std::size_t>(z)]) continue;
        const std::string& nk = x.event_info(ek).name;
        const std::string& nl = x.event_info(el).name;
        r.witness = nk.substr(nk.find('>') + 1) + " of follower " + std::to_string(k) + " with " + nl.substr(nl.find('>') + 1) +
                    " of follower " + std::to_string(l);
        break;
      }
      if (!r.witness.empty()) break;
    }
    if (r.witness.empty()) r.witness = "no start pair leads to a good state";
  }
  if (!r.certified) return r;

  // A policy of l's own state: the thesis's preference first, then, where it
  // leads out of the good states, a command good in every reachable arena
  // state sharing l's state. Each change removes an option for good, so the
  // search ends.
  const std::size_t nb = static_cast<std::size_t>(b.states());
  std::vector<std::vector<int>> options(nb);  // l's commands in b's states, preferred first
  for (std::size_t y = 0; y < nb; ++y) {
    if (!b_commands[y]) continue;
    for (const auto& [e, t] : b.out(static_cast<int>(y)))
      if (b.event_info(e).controllable) options[y].push_back(e);
    std::sort(options[y].begin(), options[y].end(), [&](int e1, int e2) {
      return preferred_rank(b.event_info(e1).name) < preferred_rank(b.event_info(e2).name);
    });
  }
  std::vector<int> to_arena_event(static_cast<std::size_t>(b.events()));
  for (int e = 0; e < b.events(); ++e) to_arena_event[static_cast<std::size_t>(e)] = *x.event(b.event_info(e).name);
  std::vector<std::size_t> choice(nb, 0);
  for (;;) {
    // The arena's states reachable with l flying choice[] (all of k's and the uncontrollable events).
    std::vector<char> reached(n, 0);
    std::deque<int> queue{x0};
    reached[static_cast<std::size_t>(x0)] = 1;
    std::vector<char> bad_choice(nb, 0);
    bool all_good = true;
    while (!queue.empty()) {
      const int s = queue.front();
      queue.pop_front();
      if (!good[static_cast<std::size_t>(s)]) all_good = false;
      const std::size_t yb = static_cast<std::size_t>(arena.pair_of[static_cast<std::size_t>(s)].second);
      int chosen = -1;
      if (b_commands[yb]) {
        if (choice[yb] >= options[yb].size()) {
          all_good = false;
          continue;
        }
        chosen = to_arena_event[static_cast<std::size_t>(options[yb][choice[yb]])];
      }
      for (const auto& [e, t] : x.out(s)) {
        if (x.event_info(e).controllable && e != chosen) continue;
        if (x.event_info(e).controllable && !good[static_cast<std::size_t>(t)]) bad_choice[yb] = 1;
        if (!reached[static_cast<std::size_t>(t)]) reached[static_cast<std::size_t>(t)] = 1, queue.push_back(t);
      }
    }
    bool moved = false;
    for (std::size_t y = 0; y < nb; ++y)
      if (bad_choice[y]) ++choice[y], moved = true;
    if (all_good && !moved) {
      r.own_state_policy.assign(nb, -1);
      for (std::size_t s = 0; s < n; ++s) {
        if (!reached[s]) continue;
        const std::size_t yb = static_cast<std::size_t>(arena.pair_of[s].second);
        if (b_commands[yb]) r.own_state_policy[yb] = options[yb][choice[yb]];
      }
      break;
    }
    if (!moved) break;  // a bad state reached with no choice left to move
  }
  return r;
}

}  // namespace hfc::des
