#include "synthesis/des/automaton.hpp"

#include <algorithm>
#include <deque>
#include <map>
#include <stdexcept>

namespace hfc::des {

int Automaton::add_state(const std::string& name, bool init, bool mark) {
  if (!state_index_.emplace(name, states()).second) throw std::invalid_argument("state \"" + name + "\" defined twice");
  state_names_.push_back(name);
  initial_.push_back(init);
  marked_.push_back(mark);
  out_.emplace_back();
  return states() - 1;
}

int Automaton::add_event(const std::string& name, bool controllable) {
  if (!event_index_.emplace(name, events()).second) throw std::invalid_argument("event \"" + name + "\" defined twice");
  events_.push_back({name, controllable});
  return events() - 1;
}

void Automaton::add_transition(int from, int e, int to) {
  if (from < 0 || from >= states() || to < 0 || to >= states()) throw std::invalid_argument("transition: unknown state");
  if (e < 0 || e >= events()) throw std::invalid_argument("transition: unknown event");
  for (const auto& [f, y] : out_[from])
    if (f == e) {
      if (y != to)
        throw std::invalid_argument("nondeterminism: \"" + state_names_[from] + "\" --" + events_[e].name + "--> both \"" +
                                    state_names_[y] + "\" and \"" + state_names_[to] + "\"");
      return;
    }
  out_[from].emplace_back(e, to);
  ++transitions_;
}

std::optional<int> Automaton::next(int x, int e) const {
  if (x < 0 || x >= states()) return std::nullopt;
  for (const auto& [f, y] : out_[x])
    if (f == e) return y;
  return std::nullopt;
}
std::optional<int> Automaton::state(const std::string& n) const {
  const auto it = state_index_.find(n);
  return it == state_index_.end() ? std::nullopt : std::optional<int>(it->second);
}
std::optional<int> Automaton::event(const std::string& n) const {
  const auto it = event_index_.find(n);
  return it == event_index_.end() ? std::nullopt : std::optional<int>(it->second);
}

std::vector<bool> accessible_states(const Automaton& g) {
  std::vector<bool> seen(g.states(), false);
  std::deque<int> q;
  for (int x = 0; x < g.states(); ++x)
    if (g.initial(x)) seen[x] = true, q.push_back(x);
  while (!q.empty()) {
    const int x = q.front();
    q.pop_front();
    for (const auto& [e, y] : g.out(x))
      if (!seen[y]) seen[y] = true, q.push_back(y);
  }
  return seen;
}

std::vector<bool> coaccessible_states(const Automaton& g) {
  std::vector<std::vector<int>> in(g.states());
  for (int x = 0; x < g.states(); ++x)
    for (const auto& [e, y] : g.out(x)) in[y].push_back(x);
  std::vector<bool> seen(g.states(), false);
  std::deque<int> q;
  for (int x = 0; x < g.states(); ++x)
    if (g.marked(x)) seen[x] = true, q.push_back(x);
  while (!q.empty()) {
    const int y = q.front();
    q.pop_front();
    for (int x : in[y])
      if (!seen[x]) seen[x] = true, q.push_back(x);
  }
  return seen;
}

Automaton restrict_to(const Automaton& g, const std::vector<bool>& keep) {
  Automaton r;
  for (int e = 0; e < g.events(); ++e) r.add_event(g.event_info(e).name, g.event_info(e).controllable);
  std::vector<int> map(g.states(), -1);
  for (int x = 0; x < g.states(); ++x)
    if (keep[x]) map[x] = r.add_state(g.state_name(x), g.initial(x), g.marked(x));
  for (int x = 0; x < g.states(); ++x)
    if (keep[x])
      for (const auto& [e, y] : g.out(x))
        if (keep[y]) r.add_transition(map[x], e, map[y]);
  return r;
}

Automaton trim(const Automaton& g) {
  const auto a = accessible_states(g), c = coaccessible_states(g);
  std::vector<bool> keep(g.states());
  for (int x = 0; x < g.states(); ++x) keep[x] = a[x] && c[x];
  return restrict_to(g, keep);
}

Product synchronous_product(const Automaton& a, const Automaton& b, const std::vector<std::pair<int, int>>& coupling,
                            std::size_t max_states) {
  Product p;
  std::vector<int> ea(0), eb(0);  // union event index -> index in a / b (-1 if private to the other)
  std::unordered_map<std::string, int> uni;
  auto add = [&](const Automaton& src, bool first) {
    for (int e = 0; e < src.events(); ++e) {
      const auto& info = src.event_info(e);
      auto it = uni.find(info.name);
      if (it == uni.end()) {
        it = uni.emplace(info.name, p.g.add_event(info.name, info.controllable)).first;
        ea.push_back(-1);
        eb.push_back(-1);
      } else if (p.g.event_info(it->second).controllable != info.controllable) {
        throw std::invalid_argument("event \"" + info.name + "\" is controllable in one automaton and not in the other");
      }
      (first ? ea : eb)[it->second] = e;
    }
  };
  add(a, true);
  add(b, false);
  // Per-automaton event maps, so the product follows each side's own
  // transitions (cost linear in the product's transitions, not states x events).
  std::vector<int> ua(a.events()), ub(b.events());
  for (int e = 0; e < p.g.events(); ++e) {
    if (ea[e] >= 0) ua[ea[e]] = e;
    if (eb[e] >= 0) ub[eb[e]] = e;
  }
  p.from_a = ua;
  std::unordered_map<std::uint64_t, int> index;
  std::deque<int> q;
  auto visit = [&](int x, int y, bool init) {
    const std::uint64_t k = (static_cast<std::uint64_t>(x) << 32) | static_cast<std::uint32_t>(y);
    const auto it = index.find(k);
    if (it != index.end()) return it->second;
    if (static_cast<std::size_t>(p.g.states()) >= max_states)
      throw std::length_error("synchronous product: more than " + std::to_string(max_states) + " states");
    const int s = p.g.add_state(a.state_name(x) + "|" + b.state_name(y), init, a.marked(x) && b.marked(y));
    index.emplace(k, s);
    p.pair_of.emplace_back(x, y);
    q.push_back(s);
    return s;
  };
  if (coupling.empty()) {
    for (int x = 0; x < a.states(); ++x)
      for (int y = 0; y < b.states(); ++y)
        if (a.initial(x) && b.initial(y)) visit(x, y, true);
  } else {
    for (auto [x, y] : coupling) visit(x, y, true);
  }
  while (!q.empty()) {
    const int s = q.front();
    q.pop_front();
    const auto [x, y] = p.pair_of[s];
    for (const auto& [e_a, nx] : a.out(x)) {
      const int u = ua[e_a];
      if (eb[u] < 0) {
        p.g.add_transition(s, u, visit(nx, y, false));  // private to a
      } else if (const auto ny = b.next(y, eb[u])) {
        p.g.add_transition(s, u, visit(nx, *ny, false));  // shared: both move
      }
    }
    for (const auto& [e_b, ny] : b.out(y)) {
      const int u = ub[e_b];
      if (ea[u] < 0) p.g.add_transition(s, u, visit(x, ny, false));  // private to b
    }
  }
  return p;
}

Automaton parallel(const Automaton& a, const Automaton& b, const std::vector<std::pair<int, int>>& coupling) {
  return synchronous_product(a, b, coupling).g;
}

// The greatest fixpoint of "remove the states where an uncontrollable plant
// event leaves the kept product, then the states that cannot reach a marked
// kept state" (Wonham's SupCon), computed with a worklist over reverse edges:
// each removal is propagated once, instead of one sweep and one copy of the
// product per removal wave (the copies were most of the four-follower wedge's
// synthesis time: docs/benchmarks.md "Many followers"). The textbook iteration
// is kept in tests/des/test_automaton.cpp as the reference it must equal.
Automaton supcon(const Automaton& plant, const Automaton& spec, const std::vector<std::pair<int, int>>& coupling) {
  const Product p = synchronous_product(plant, spec, coupling);
  const int n = p.g.states();
  // Which product events are the plant's uncontrollable ones.
  std::vector<char> uncontrollable(static_cast<std::size_t>(p.g.events()), 0);
  for (int e = 0; e < plant.events(); ++e)
    if (!plant.event_info(e).controllable && p.from_a[e] >= 0) uncontrollable[static_cast<std::size_t>(p.from_a[e])] = 1;
  std::vector<std::vector<std::pair<int, int>>> into(static_cast<std::size_t>(n));  // t -> (s, event) for s -event-> t
  for (int x = 0; x < n; ++x)
    for (const auto& [e, y] : p.g.out(x)) into[static_cast<std::size_t>(y)].emplace_back(x, e);
  std::vector<char> keep(static_cast<std::size_t>(n), 1);
  std::vector<int> removed;
  auto remove = [&](int x) {
    if (keep[static_cast<std::size_t>(x)]) keep[static_cast<std::size_t>(x)] = 0, removed.push_back(x);
  };
  // Bad from the start: the plant allows an uncontrollable event the specification does not follow.
  for (int x = 0; x < n; ++x)
    for (const auto& [e, to] : plant.out(p.pair_of[static_cast<std::size_t>(x)].first))
      if (!plant.event_info(e).controllable && !p.g.next(x, p.from_a[e])) {
        remove(x);
        break;
      }
  std::vector<char> co(static_cast<std::size_t>(n));
  std::vector<int> stack;
  for (;;) {
    while (!removed.empty()) {  // an uncontrollable step into a removed state makes its source bad
      const int t = removed.back();
      removed.pop_back();
      for (const auto& [x, e] : into[static_cast<std::size_t>(t)])
        if (uncontrollable[static_cast<std::size_t>(e)]) remove(x);
    }
    std::fill(co.begin(), co.end(), 0);
    for (int x = 0; x < n; ++x)
      if (keep[static_cast<std::size_t>(x)] && p.g.marked(x)) co[static_cast<std::size_t>(x)] = 1, stack.push_back(x);
    while (!stack.empty()) {
      const int t = stack.back();
      stack.pop_back();
      for (const auto& [x, e] : into[static_cast<std::size_t>(t)])
        if (keep[static_cast<std::size_t>(x)] && !co[static_cast<std::size_t>(x)]) co[static_cast<std::size_t>(x)] = 1, stack.push_back(x);
    }
    for (int x = 0; x < n; ++x)
      if (keep[static_cast<std::size_t>(x)] && !co[static_cast<std::size_t>(x)]) remove(x);
    if (removed.empty()) break;
  }
  return trim(restrict_to(p.g, std::vector<bool>(keep.begin(), keep.end())));
}

Automaton with_prefix(const Automaton& g, const std::string& prefix) {
  Automaton r;
  for (int e = 0; e < g.events(); ++e) r.add_event(prefix + g.event_info(e).name, g.event_info(e).controllable);
  for (int x = 0; x < g.states(); ++x) r.add_state(prefix + g.state_name(x), g.initial(x), g.marked(x));
  for (int x = 0; x < g.states(); ++x)
    for (const auto& [e, y] : g.out(x)) r.add_transition(x, e, y);
  return r;
}

Projection natural_projection(const Automaton& g, const std::vector<bool>& kept, bool from_every_state,
                              std::size_t max_elements) {
  if (static_cast<int>(kept.size()) != g.events())
    throw std::invalid_argument("natural_projection: kept has " + std::to_string(kept.size()) + " entries for " +
                                std::to_string(g.events()) + " events");
  Projection p;
  std::vector<int> to_p(g.events(), -1);
  for (int e = 0; e < g.events(); ++e)
    if (kept[e]) to_p[e] = p.g.add_event(g.event_info(e).name, g.event_info(e).controllable);
  // Closure under the erased events, sorted.
  std::vector<char> mark(g.states(), 0);
  auto closure = [&](std::vector<int> s) {
    std::vector<int> stack = s;
    for (int x : s) mark[x] = 1;
    while (!stack.empty()) {
      const int x = stack.back();
      stack.pop_back();
      for (const auto& [e, y] : g.out(x))
        if (!kept[e] && !mark[y]) mark[y] = 1, s.push_back(y), stack.push_back(y);
    }
    for (int x : s) mark[x] = 0;
    std::sort(s.begin(), s.end());
    return s;
  };
  std::map<std::vector<int>, int> index;
  std::deque<int> q;
  std::size_t elements = 0;
  auto visit = [&](std::vector<int> s, bool init) {
    const auto it = index.find(s);
    if (it != index.end()) return it->second;
    if ((elements += s.size()) > max_elements)
      throw std::length_error("natural_projection: the subsets exceed " + std::to_string(max_elements) + " states");
    bool m = false;
    for (int x : s) m = m || g.marked(x);
    const int k = p.g.add_state("P" + std::to_string(p.g.states()), init, m);
    index.emplace(s, k);
    p.subset.push_back(std::move(s));
    q.push_back(k);
    return k;
  };
  std::vector<int> init;
  for (int x = 0; x < g.states(); ++x)
    if (g.initial(x)) init.push_back(x);
  visit(closure(init), true);
  if (from_every_state) {
    p.of_state.resize(g.states());
    for (int x = 0; x < g.states(); ++x) p.of_state[x] = visit(closure({x}), false);
  }
  std::map<int, std::vector<int>> next;  // projected event -> successor states
  while (!q.empty()) {
    const int k = q.front();
    q.pop_front();
    next.clear();
    for (int x : p.subset[k])
      for (const auto& [e, y] : g.out(x))
        if (kept[e]) next[to_p[e]].push_back(y);
    for (auto& [e, ys] : next) {
      std::sort(ys.begin(), ys.end());
      ys.erase(std::unique(ys.begin(), ys.end()), ys.end());
      const int t = visit(closure(std::move(ys)), false);
      p.g.add_transition(k, e, t);
    }
  }
  return p;
}

std::vector<int> marked_future_classes(const Automaton& g) {
  const auto co = coaccessible_states(g);
  std::vector<int> cls(g.states(), -1);
  for (int x = 0; x < g.states(); ++x)
    if (co[x]) cls[x] = g.marked(x) ? 1 : 0;
  // Refine by (class, the classes reached by each event) until the count is stable.
  for (std::size_t count = 0;;) {
    std::map<std::vector<int>, int> ids;
    std::vector<int> refined(g.states(), -1);
    std::vector<int> sig;
    for (int x = 0; x < g.states(); ++x) {
      if (cls[x] < 0) continue;
      sig.assign(1, cls[x]);
      std::vector<std::pair<int, int>> moves;
      for (const auto& [e, y] : g.out(x))
        if (cls[y] >= 0) moves.emplace_back(e, cls[y]);
      std::sort(moves.begin(), moves.end());
      for (const auto& [e, c] : moves) sig.push_back(e), sig.push_back(c);
      refined[x] = ids.emplace(sig, static_cast<int>(ids.size())).first->second;
    }
    cls = std::move(refined);
    if (ids.size() == count) return cls;
    count = ids.size();
  }
}

Automaton minimise(const Automaton& g) {
  int init = -1;
  for (int x = 0; x < g.states(); ++x)
    if (g.initial(x)) {
      if (init >= 0) throw std::invalid_argument("minimise: more than one initial state");
      init = x;
    }
  if (init < 0) throw std::invalid_argument("minimise: no initial state");
  const auto cls = marked_future_classes(g);
  Automaton m;
  for (int e = 0; e < g.events(); ++e) m.add_event(g.event_info(e).name, g.event_info(e).controllable);
  if (cls[init] < 0) return m;  // empty marked language
  std::map<int, int> state_of;  // class -> state of m
  // Every state of a class has the same signature: expanding one per class suffices.
  std::deque<int> q{init};
  state_of[cls[init]] = m.add_state("M0", true, g.marked(init));
  while (!q.empty()) {
    const int x = q.front();
    q.pop_front();
    const int s = state_of[cls[x]];
    for (const auto& [e, y] : g.out(x)) {
      if (cls[y] < 0) continue;
      auto it = state_of.find(cls[y]);
      if (it == state_of.end()) {
        it = state_of.emplace(cls[y], m.add_state("M" + std::to_string(m.states()), false, g.marked(y))).first;
        q.push_back(y);
      }
      m.add_transition(s, e, it->second);
    }
  }
  return m;
}

}  // namespace hfc::des
