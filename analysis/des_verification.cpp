#include "analysis/des_verification.hpp"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <deque>
#include <exception>
#include <map>
#include <optional>
#include <random>
#include <set>
#include <stdexcept>
#include <thread>
#include <unordered_map>
#include <unordered_set>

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

bool is_observer(const Automaton& g, const std::vector<bool>& kept, std::size_t max_elements) {
  if (!is_nonblocking(g)) throw std::invalid_argument("is_observer: the automaton is blocking (a precondition)");
  const Projection p = natural_projection(g, kept, true, max_elements);
  const auto cls = marked_future_classes(p.g);
  const auto reach = accessible_states(p.g);
  for (int q = 0; q < p.g.states(); ++q) {
    if (!reach[q]) continue;
    for (int x : p.subset[q])
      if (cls[p.of_state[x]] != cls[q]) return false;
  }
  return true;
}

namespace {

int initial_count(const Automaton& g) {
  int n = 0;
  for (int x = 0; x < g.states(); ++x) n += g.initial(x) ? 1 : 0;
  return n;
}

std::unordered_set<std::string> alphabet(const Automaton& g) {
  std::unordered_set<std::string> a;
  for (int e = 0; e < g.events(); ++e) a.insert(g.event_info(e).name);
  return a;
}

bool share_events(const Automaton& a, const Automaton& b) {
  for (int e = 0; e < a.events(); ++e)
    if (b.event(a.event_info(e).name)) return true;
  return false;
}

}  // namespace

NonconflictVerdict verify_nonconflict(std::vector<Automaton> comps, std::size_t budget, CompositionOrder order) {
  NonconflictVerdict v;
  for (std::size_t k = 0; k < comps.size(); ++k) {
    if (initial_count(comps[k]) > 1)
      throw std::invalid_argument("verify_nonconflict: component " + std::to_string(k) +
                                  " has more than one initial state (give it a start state)");
    comps[k] = trim(comps[k]);
    if (comps[k].states() == 0) {  // an empty marked language: the product is empty, vacuously nonblocking
      v.proved = v.nonconflicting = true;
      v.reason = "component " + std::to_string(k) + " has an empty marked language: the product is empty";
      return v;
    }
    v.largest_states = std::max<std::size_t>(v.largest_states, comps[k].states());
  }
  if (comps.empty()) {
    v.proved = v.nonconflicting = true;
    v.reason = "no components";
    return v;
  }
  // Every component nonblocking so far (trimmed originals, abstractions of
  // nonblocking composites): the invariant under which abstraction is sound.
  bool exact = false;
  while (comps.size() > 1) {
    // A component sharing nothing with the rest: the product is nonblocking iff
    // it and the rest's product are (both nonempty).
    bool dropped = false;
    for (std::size_t k = 0; k < comps.size() && !dropped; ++k) {
      bool shares = false;
      for (std::size_t l = 0; l < comps.size() && !shares; ++l) shares = l != k && share_events(comps[k], comps[l]);
      if (shares) continue;
      if (!is_nonblocking(comps[k])) {
        v.proved = true;
        v.reason = "a composite that shares no event with the rest blocks";
        return v;
      }
      comps.erase(comps.begin() + static_cast<std::ptrdiff_t>(k));
      dropped = true;
    }
    if (dropped) continue;
    std::size_t a = 0, b = 1;
    if (order == CompositionOrder::SmallestProductFirst) {
      double best = INFINITY;
      for (std::size_t k = 0; k < comps.size(); ++k)
        for (std::size_t l = k + 1; l < comps.size(); ++l) {
          const double size = static_cast<double>(comps[k].states()) * comps[l].states();
          if (size < best && share_events(comps[k], comps[l])) best = size, a = k, b = l;
        }
    } else {
      for (b = 1; b < comps.size() && !share_events(comps[0], comps[b]); ++b) {
      }
    }
    Automaton c;
    try {
      c = synchronous_product(comps[a], comps[b], {}, budget).g;
    } catch (const std::length_error&) {
      v.largest_states = std::max(v.largest_states, budget);
      v.reason = "a composite exceeds the budget of " + std::to_string(budget) + " states";
      return v;
    }
    ++v.compositions;
    v.largest_states = std::max<std::size_t>(v.largest_states, c.states());
    comps.erase(comps.begin() + static_cast<std::ptrdiff_t>(b));
    comps.erase(comps.begin() + static_cast<std::ptrdiff_t>(a));
    if (!exact && !is_nonblocking(c)) exact = true;
    if (!exact) {
      std::unordered_set<std::string> used;
      for (const Automaton& r : comps)
        for (const auto& e : alphabet(r)) used.insert(e);
      std::vector<bool> kept(c.events());
      bool erases = false;
      for (int e = 0; e < c.events(); ++e) erases |= !(kept[e] = used.count(c.event_info(e).name) > 0);
      bool observer = false;
      try {
        observer = erases && is_observer(c, kept, 20 * budget);
      } catch (const std::length_error&) {
        observer = false;  // too costly to decide: keep the composite whole
      }
      if (observer) {
        c = minimise(natural_projection(c, kept).g);
        ++v.abstractions;
      } else {
        c = minimise(c);
      }
    }
    comps.push_back(std::move(c));
  }
  v.proved = true;
  v.nonconflicting = is_nonblocking(comps[0]);
  v.reason = v.nonconflicting ? "the last composite is nonblocking" : "the last composite blocks";
  if (exact && v.nonconflicting) v.reason += " (composed exactly after a blocking composite)";
  return v;
}

namespace {

// The reachable synchronous product of several automata, keeping each state's
// tuple of component states (events matched by name). Throws std::length_error
// past max_states.
struct TupleProduct {
  std::vector<std::vector<int>> tuple;
  std::vector<std::vector<std::pair<std::string, int>>> out;  // (event name, successor)
};

TupleProduct tuple_product(const std::vector<const Automaton*>& comps, std::size_t max_states) {
  TupleProduct p;
  std::map<std::vector<int>, int> index;
  std::deque<int> q;
  auto visit = [&](std::vector<int> t) {
    const auto it = index.find(t);
    if (it != index.end()) return it->second;
    if (p.tuple.size() >= max_states) throw std::length_error("tuple product: over the state budget");
    const int k = static_cast<int>(p.tuple.size());
    index.emplace(t, k);
    p.tuple.push_back(std::move(t));
    p.out.emplace_back();
    q.push_back(k);
    return k;
  };
  std::vector<int> init;
  for (const Automaton* c : comps) {
    int x0 = -1;
    for (int x = 0; x < c->states() && x0 < 0; ++x)
      if (c->initial(x)) x0 = x;
    if (x0 < 0) return p;  // an empty component: an empty product
    init.push_back(x0);
  }
  visit(init);
  while (!q.empty()) {
    const int k = q.front();
    q.pop_front();
    std::vector<std::string> candidates;
    for (std::size_t i = 0; i < comps.size(); ++i)
      for (const auto& [e, y] : comps[i]->out(p.tuple[k][i])) candidates.push_back(comps[i]->event_info(e).name);
    std::sort(candidates.begin(), candidates.end());
    candidates.erase(std::unique(candidates.begin(), candidates.end()), candidates.end());
    for (const std::string& name : candidates) {
      std::vector<int> next = p.tuple[k];
      bool enabled = true;
      for (std::size_t i = 0; i < comps.size() && enabled; ++i) {
        const auto e = comps[i]->event(name);
        if (!e) continue;  // private to the others
        const auto y = comps[i]->next(next[i], *e);
        if (y) next[i] = *y;
        else enabled = false;
      }
      if (enabled) {
        const int t = visit(std::move(next));
        p.out[k].emplace_back(name, t);
      }
    }
  }
  return p;
}

bool owned_by(const std::string& event, int follower) { return event.rfind(follower_prefix(follower), 0) == 0; }

}  // namespace

NonconflictVerdict priority_nonconflict(const LocalModularSupervisors& s, std::size_t budget) {
  NonconflictVerdict v;
  const int n = static_cast<int>(s.follower.size());
  for (int k = 1; k <= n; ++k) {  // (a)
    const Automaton& sk = s.follower[k - 1];
    if (sk.states() == 0 || !is_nonblocking(sk)) {
      v.reason = "(a) follower " + std::to_string(k) + "'s own supervisor is empty or blocks";
      return v;
    }
  }
  for (const PairSupervisor& pr : s.pairs) {  // (b)
    if (pr.k >= pr.l || pr.k < 1 || pr.l > n) throw std::invalid_argument("priority_nonconflict: a pair is not (k < l) within 1..N");
    const Automaton& sk = s.follower[pr.k - 1];
    Product p;
    try {
      p = synchronous_product(sk, pr.supervisor, {}, budget);
    } catch (const std::length_error&) {  // unproved, as in (c): the budget bounds every product built
      v.reason = "(b) followers " + std::to_string(pr.k) + " and " + std::to_string(pr.l) + ": the product exceeds the budget of " +
                 std::to_string(budget);
      return v;
    }
    v.largest_states = std::max<std::size_t>(v.largest_states, p.g.states());
    for (int t = 0; t < p.g.states(); ++t)
      for (const auto& [e, y] : sk.out(p.pair_of[t].first))
        if (!p.g.next(t, p.from_a[e])) {
          v.reason = "(b) the pair supervisor of followers " + std::to_string(pr.k) + " and " + std::to_string(pr.l) +
                     " disables \"" + sk.event_info(e).name + "\", an event of the follower with way";
          return v;
        }
  }
  for (int l = 1; l <= n; ++l) {  // (c)
    std::vector<const Automaton*> comps{&s.follower[l - 1]};
    std::vector<int> higher;
    for (const PairSupervisor& pr : s.pairs)
      if (pr.l == l) comps.push_back(&pr.supervisor), higher.push_back(pr.k);
    if (higher.empty()) continue;  // (a) covers it
    const std::size_t n_pairs = higher.size();
    for (int k : higher) comps.push_back(&s.follower[k - 1]);
    TupleProduct p;
    try {
      p = tuple_product(comps, budget);
    } catch (const std::length_error&) {
      v.reason = "(c) follower " + std::to_string(l) + ": the local product exceeds the budget of " + std::to_string(budget);
      return v;
    }
    v.largest_states = std::max(v.largest_states, p.tuple.size());
    ++v.compositions;
    const std::size_t m = p.tuple.size();
    auto all_marked = [&](std::size_t t, std::size_t from, std::size_t to) {
      for (std::size_t i = from; i < to; ++i)
        if (!comps[i]->marked(p.tuple[t][i])) return false;
      return true;
    };
    // Backwards from the targets over follower l's events.
    std::vector<std::vector<int>> in(m);
    for (std::size_t t = 0; t < m; ++t)
      for (const auto& [name, u] : p.out[t])
        if (owned_by(name, l)) in[u].push_back(static_cast<int>(t));
    std::vector<char> good(m, 0);
    std::deque<int> q;
    for (std::size_t t = 0; t < m; ++t)
      if (all_marked(t, 0, 1 + n_pairs)) good[t] = 1, q.push_back(static_cast<int>(t));
    while (!q.empty()) {
      const int u = q.front();
      q.pop_front();
      for (int t : in[u])
        if (!good[t]) good[t] = 1, q.push_back(t);
    }
    for (std::size_t t = 0; t < m; ++t)
      if (all_marked(t, 1 + n_pairs, comps.size()) && !good[t]) {
        v.reason = "(c) follower " + std::to_string(l) + " cannot reach its marked states alone from \"" +
                   comps[0]->state_name(p.tuple[t][0]) + "\" with the followers with way marked";
        return v;
      }
  }
  v.proved = v.nonconflicting = true;
  v.reason = "priority certificate: (a), (b), (c) hold for every follower and pair";
  return v;
}

namespace {

// The whole product of the components, stepped without being built.
struct OnTheFly {
  const std::vector<Automaton>& comps;
  std::optional<std::vector<int>> step(const std::vector<int>& x, const std::string& name) const {
    std::vector<int> y = x;
    bool any = false;
    for (std::size_t i = 0; i < comps.size(); ++i) {
      const auto e = comps[i].event(name);
      if (!e) continue;
      const auto n = comps[i].next(x[i], *e);
      if (!n) return std::nullopt;
      y[i] = *n;
      any = true;
    }
    if (!any) return std::nullopt;
    return y;
  }
  std::vector<std::string> enabled(const std::vector<int>& x) const {
    std::set<std::string> names;
    for (std::size_t i = 0; i < comps.size(); ++i)
      for (const auto& [e, y] : comps[i].out(x[i])) names.insert(comps[i].event_info(e).name);
    std::vector<std::string> out;
    for (const auto& n : names)
      if (step(x, n)) out.push_back(n);
    return out;
  }
  bool marked(const std::vector<int>& x, const std::vector<std::size_t>& which) const {
    for (std::size_t i : which)
      if (!comps[i].marked(x[i])) return false;
    return true;
  }
};

}  // namespace

StrategyReplay replay_priority_strategy(const LocalModularSupervisors& s, int walks, int max_steps, unsigned seed) {
  StrategyReplay r;
  const std::vector<Automaton> comps = s.components();
  const OnTheFly j{comps};
  const int n = static_cast<int>(s.follower.size());
  std::vector<std::size_t> all(comps.size());
  for (std::size_t i = 0; i < all.size(); ++i) all[i] = i;
  std::vector<int> x0(comps.size(), 0);
  for (std::size_t i = 0; i < comps.size(); ++i) {
    int k = 0;
    while (k < comps[i].states() && !comps[i].initial(k)) ++k;
    if (k == comps[i].states()) {
      r.failure = "component " + std::to_string(i) + " has no initial state";
      return r;
    }
    x0[i] = k;
  }
  std::mt19937 rng(seed);
  for (int w = 0; w < walks; ++w) {
    std::vector<int> x = x0;
    for (int t = std::uniform_int_distribution<int>(0, max_steps)(rng); t > 0; --t) {
      const auto en = j.enabled(x);
      if (en.empty()) break;
      x = *j.step(x, en[std::uniform_int_distribution<std::size_t>(0, en.size() - 1)(rng)]);
    }
    for (int l = 1; l <= n; ++l) {
      std::vector<std::size_t> target{static_cast<std::size_t>(l - 1)};
      for (std::size_t q = 0; q < s.pairs.size(); ++q)
        if (s.pairs[q].l == l) target.push_back(s.follower.size() + q);
      std::set<std::vector<int>> seen{x};
      std::deque<std::vector<int>> frontier{x};
      bool reached = false;
      while (!frontier.empty() && !reached) {
        const auto y = frontier.front();
        frontier.pop_front();
        if (j.marked(y, target)) {
          x = y;
          reached = true;
          break;
        }
        for (const auto& e : j.enabled(y))
          if (owned_by(e, l))
            if (auto z = j.step(y, e); z && seen.insert(*z).second) frontier.push_back(*z);
      }
      if (!reached) {
        r.failure = "walk " + std::to_string(w) + ": follower " + std::to_string(l) + " cannot reach its marked states alone";
        return r;
      }
    }
    if (!j.marked(x, all)) {
      r.failure = "walk " + std::to_string(w) + ": not every component is marked at the end";
      return r;
    }
    ++r.walks;
  }
  r.passed = true;
  return r;
}

namespace {

// A follower's own supervisor started in its start set, and the cells it may occupy in each state.
struct StartedFollower {
  Automaton started;
  std::vector<std::vector<int>> occupancy;
  bool refuses = false;  ///< some region of the start set is not taken
};

StartedFollower start_follower(const MultiFollowerProblem& p, const Automaton& s_k, int id, const std::vector<formation::CellIndex>& starts) {
  if (starts.empty()) throw std::invalid_argument("starts[" + std::to_string(id - 1) + "]: no region");
  StartedFollower f;
  f.started = started_in(s_k, id, starts);
  // Taken from every region of its start set: one start event kept per region.
  std::size_t taken = 0;
  for (int x = 0; x < f.started.states(); ++x)
    if (f.started.initial(x)) taken += f.started.out(x).size();
  f.refuses = taken != starts.size();
  f.occupancy = follower_occupancy(p, f.started, id);
  return f;
}

// Whether two started followers (k < l, 1-based) ever occupy a cell pair of `unsafe`: over their reachable
// product (Product) or over the Cartesian product of what each reaches alone (Independent, exact when they
// share no event, which is checked). Returns the product's (or the two sets' multiplied) size and the witness.
struct PairJudgement {
  std::size_t states = 0;
  bool separated = true;
  std::string witness;
};
template <class Unsafe>  // bool(int i, int j): cell i around k's slot and cell j around l's too close
PairJudgement judge_pair(const formation::PolarPartition& part, const StartedFollower& a, int k, const StartedFollower& b, int l,
                         Unsafe&& unsafe, SeparationMethod method) {
  PairJudgement r;
  const std::size_t n = static_cast<std::size_t>(part.cell_count());
  auto cell_name = [&](int c) { return region_name(formation::CellIndex{c / part.sectors() + 1, c % part.sectors() + 1}); };
  auto judge = [&](const std::vector<int>& ci, const std::vector<int>& cj) {
    for (int i : ci)
      for (int j : cj)
        if (r.separated && unsafe(i, j)) {
          r.separated = false;
          r.witness = cell_name(i) + " of follower " + std::to_string(k) + " and " + cell_name(j) + " of follower " + std::to_string(l);
        }
  };
  if (method == SeparationMethod::Product) {
    const Product prod = synchronous_product(a.started, b.started);
    r.states = static_cast<std::size_t>(prod.g.states());
    for (const auto& [x, y] : prod.pair_of) judge(a.occupancy[static_cast<std::size_t>(x)], b.occupancy[static_cast<std::size_t>(y)]);
    return r;
  }
  for (int e = 0; e < a.started.events(); ++e)
    if (b.started.event(a.started.event_info(e).name))
      throw std::logic_error("own_supervisors_separate: followers " + std::to_string(k) + " and " + std::to_string(l) + " share the event " +
                             a.started.event_info(e).name);
  auto cells = [&](const StartedFollower& f) {
    std::vector<char> seen(n, 0);
    for (const auto& occ : f.occupancy)
      for (int c : occ) seen[static_cast<std::size_t>(c)] = 1;
    std::vector<int> out;
    for (std::size_t c = 0; c < n; ++c)
      if (seen[c]) out.push_back(static_cast<int>(c));
    return out;
  };
  r.states = static_cast<std::size_t>(a.started.states()) * static_cast<std::size_t>(b.started.states());
  judge(cells(a), cells(b));
  return r;
}

}  // namespace

OwnSeparationVerdict own_supervisors_separate(const MultiFollowerProblem& p, const LocalModularSupervisors& s,
                                              const std::vector<std::vector<formation::CellIndex>>& starts, SeparationMethod method) {
  if (starts.size() != s.follower.size())
    throw std::invalid_argument("starts: " + std::to_string(starts.size()) + " start sets for " + std::to_string(s.follower.size()) + " followers");
  OwnSeparationVerdict v;
  std::vector<StartedFollower> started;
  for (std::size_t k = 0; k < s.follower.size(); ++k) {
    started.push_back(start_follower(p, s.follower[k], static_cast<int>(k) + 1, starts[k]));
    if (started.back().refuses) v.refused_starts.push_back(static_cast<int>(k) + 1);
  }
  if (!v.refused_starts.empty()) return v.separated = false, v;
  for (const PairSupervisor& ps : s.pairs) {
    const std::vector<char> unsafe = unsafe_cell_pairs(p, ps.k, ps.l);
    const std::size_t n = static_cast<std::size_t>(p.partition.cell_count());
    const PairJudgement j = judge_pair(p.partition, started[static_cast<std::size_t>(ps.k - 1)], ps.k, started[static_cast<std::size_t>(ps.l - 1)],
                                       ps.l, [&](int a, int b) { return unsafe[static_cast<std::size_t>(a) * n + static_cast<std::size_t>(b)] != 0; },
                                       method);
    v.separated = v.separated && j.separated;
    v.pairs.push_back({ps.k, ps.l, j.states, j.separated, j.witness});
  }
  return v;
}

OutOfStepVerdict own_supervisors_separate_out_of_step(const std::vector<MultiFollowerProblem>& stages,
                                                      const std::vector<LocalModularSupervisors>& own,
                                                      const std::vector<std::vector<std::vector<formation::CellIndex>>>& starts,
                                                      SeparationMethod method, int threads) {
  if (stages.empty()) throw std::invalid_argument("stages: none");
  if (threads < 0) throw std::invalid_argument("threads: " + std::to_string(threads) + ", expected 0 (every core) or more");
  if (own.size() != stages.size() || starts.size() != stages.size())
    throw std::invalid_argument("own, starts: " + std::to_string(own.size()) + " and " + std::to_string(starts.size()) + " for " +
                                std::to_string(stages.size()) + " stages");
  const MultiFollowerProblem& p0 = stages.front();
  const std::size_t n = p0.offsets.size();
  for (std::size_t s = 0; s < stages.size(); ++s) {
    const MultiFollowerProblem& p = stages[s];
    const std::string at = "stages[" + std::to_string(s) + "]";
    if (p.offsets.size() != n || own[s].follower.size() != n || starts[s].size() != n)
      throw std::invalid_argument(at + ": " + std::to_string(p.offsets.size()) + " offsets, " + std::to_string(own[s].follower.size()) +
                                  " supervisors, " + std::to_string(starts[s].size()) + " start sets for " + std::to_string(n) + " followers");
    // One partition, separation and uncertainty: the unsafe cell pairs of two stages are read in either's terms.
    if (p.partition.cell_count() != p0.partition.cell_count() || p.partition.horizon_radius() != p0.partition.horizon_radius() ||
        p.separation_m != p0.separation_m || p.position_uncertainty_m != p0.position_uncertainty_m || p.resolution_m != p0.resolution_m)
      throw std::invalid_argument(at + ": partition, separation_m, position_uncertainty_m or resolution_m differs from stage 0's");
  }
  OutOfStepVerdict v;
  std::vector<std::vector<StartedFollower>> started(stages.size());
  for (std::size_t s = 0; s < stages.size(); ++s)
    for (std::size_t k = 0; k < n; ++k) {
      started[s].push_back(start_follower(stages[s], own[s].follower[k], static_cast<int>(k) + 1, starts[s][k]));
      if (started[s].back().refuses) v.refused_starts.emplace_back(static_cast<int>(s), static_cast<int>(k) + 1);
    }
  if (!v.refused_starts.empty()) return v.separated = false, v;
  // Follower k at stage a against follower l at stage b: the shift between their slots.
  auto shift_of = [&](std::size_t k, std::size_t a, std::size_t l, std::size_t b) -> Eigen::Vector2d {
    return stages[a].offsets[k] - stages[b].offsets[l];
  };
  for (std::size_t k = 0; k < n; ++k)
    for (std::size_t l = k + 1; l < n; ++l)
      for (std::size_t a = 0; a < stages.size(); ++a)
        for (std::size_t b = 0; b < stages.size(); ++b) {
          if (a == b) continue;  // followers in step: own_supervisors_separate
          if (horizons_apart_for_shift(p0, shift_of(k, a, l, b))) ++v.apart;
          else v.pairs.push_back({static_cast<int>(k) + 1, static_cast<int>(l) + 1, static_cast<int>(a), static_cast<int>(b), 0, true, ""});
        }
  // Each combination judged alone into its own place: the verdict does not depend on the threads or their timing.
  // Why threads here: the Product dominates a plan's time (30 of 43 s for the wedge there and back, measured).
  std::vector<std::exception_ptr> failed(v.pairs.size());
  std::atomic<std::size_t> next{0};
  auto work = [&] {
    for (std::size_t i = next++; i < v.pairs.size(); i = next++) {
      OutOfStepVerdict::Pair& q = v.pairs[i];
      const auto k = static_cast<std::size_t>(q.k - 1), l = static_cast<std::size_t>(q.l - 1);
      const auto a = static_cast<std::size_t>(q.stage_k), b = static_cast<std::size_t>(q.stage_l);
      try {
        const PairJudgement j = judge_pair(p0.partition, started[a][k], q.k, started[b][l], q.l,
                                           UnsafeCellPairsOnDemand(p0, shift_of(k, a, l, b)), method);
        q.states = j.states, q.separated = j.separated, q.witness = j.witness;
      } catch (...) {
        failed[i] = std::current_exception();
      }
    }
  };
  const unsigned cores = std::max(1u, std::thread::hardware_concurrency());
  const std::size_t workers = std::min<std::size_t>(threads == 0 ? cores : static_cast<unsigned>(threads), v.pairs.size());
  std::vector<std::thread> pool;
  for (std::size_t t = 1; t < workers; ++t) pool.emplace_back(work);
  work();
  for (std::thread& t : pool) t.join();
  for (const std::exception_ptr& e : failed)
    if (e) std::rethrow_exception(e);  // the first in the combinations' order
  for (const OutOfStepVerdict::Pair& q : v.pairs) v.separated = v.separated && q.separated;
  return v;
}

}  // namespace hfc::des
