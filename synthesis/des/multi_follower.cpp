#include "synthesis/des/multi_follower.hpp"

#include <algorithm>
#include <cmath>
#include <map>
#include <stdexcept>

#include "synthesis/formation/cell_separation.hpp"

namespace hfc::des {

using formation::CellIndex;

void validate(const MultiFollowerProblem& p) {
  if (p.offsets.empty()) throw std::invalid_argument("offsets: at least one follower is needed");
  for (std::size_t k = 0; k < p.offsets.size(); ++k)
    if (!p.offsets[k].allFinite()) throw std::invalid_argument("offsets[" + std::to_string(k) + "]: not finite");
  if (!std::isfinite(p.separation_m) || p.separation_m <= 0)
    throw std::invalid_argument("separation_m: must be finite and > 0 (m)");
  if (!std::isfinite(p.position_uncertainty_m) || p.position_uncertainty_m < 0)
    throw std::invalid_argument("position_uncertainty_m: must be finite and >= 0 (m)");
  if (!std::isfinite(p.resolution_m) || p.resolution_m <= 0)
    throw std::invalid_argument("resolution_m: must be finite and > 0 (m)");
}

std::string follower_prefix(int k) { return "f" + std::to_string(k) + ":"; }

namespace {

// g with a fresh initial state prefix + "start" and, for each initial state x
// of g, a controllable prefix + "start>" + (x's name less `strip`) into x,
// which stops being initial.
Automaton with_start(const Automaton& g, const std::string& prefix, const std::string& strip) {
  Automaton r;
  for (int e = 0; e < g.events(); ++e) r.add_event(g.event_info(e).name, g.event_info(e).controllable);
  for (int x = 0; x < g.states(); ++x) r.add_state(g.state_name(x), false, g.marked(x));
  const int start = r.add_state(prefix + "start", true, false);
  for (int x = 0; x < g.states(); ++x) {
    for (const auto& [e, y] : g.out(x)) r.add_transition(x, e, y);
    if (g.initial(x)) r.add_transition(start, r.add_event(prefix + "start>" + g.state_name(x).substr(strip.size()), true), x);
  }
  return r;
}

CellIndex cell_of_index(const formation::PolarPartition& p, int c) { return {c / p.sectors() + 1, c % p.sectors() + 1}; }

// The cells (indices of the cell graph) a follower may occupy in each state of
// its plant G_k (follower_plant's state order).
std::vector<std::vector<int>> occupancy(const CellGraph& g, const Automaton& plant, const std::string& prefix) {
  std::map<std::string, std::vector<int>> by_name;
  std::vector<int> ring1;
  for (std::size_t c = 0; c < g.names.size(); ++c) {
    by_name[g.names[c]] = {static_cast<int>(c)};
    if (g.ring[c] == 1) ring1.push_back(static_cast<int>(c));
    for (const auto& m : g.moves[c]) by_name[detection_name(g.names[c], g.names[m.to])] = {static_cast<int>(c), m.to};
  }
  for (std::size_t c = 0; c < g.names.size(); ++c)
    if (g.ring[c] == 1) by_name[keep_element_name(g.names[c])] = ring1;
  std::vector<std::vector<int>> occ(plant.states());
  for (int x = 0; x < plant.states(); ++x) {
    const std::string name = plant.state_name(x).substr(prefix.size());
    if (name == "start") continue;
    const auto it = by_name.find(name);
    if (it == by_name.end()) throw std::logic_error("multi_follower: no cells for plant state \"" + name + "\"");
    occ[x] = it->second;
  }
  return occ;
}

// The same cells for a supervisor SupCon(G_k, ...): its states are named
// "<state of G_k>|<state of the specification>".
std::vector<std::vector<int>> occupancy_of_supervisor(const CellGraph& g, const Automaton& s, const std::string& prefix) {
  const Automaton plant = follower_plant(g, prefix);
  const auto occ = occupancy(g, plant, prefix);
  std::vector<std::vector<int>> out(s.states());
  for (int x = 0; x < s.states(); ++x) {
    const std::string& name = s.state_name(x);
    const auto y = plant.state(name.substr(0, name.find('|')));
    if (!y) throw std::logic_error("multi_follower: supervisor state \"" + name + "\" names no plant state");
    out[x] = occ[*y];
  }
  return out;
}

// g with each event's controllability replaced by controllable(event).
template <class F>
Automaton relabelled(const Automaton& g, F controllable) {
  Automaton r;
  for (int e = 0; e < g.events(); ++e) r.add_event(g.event_info(e).name, controllable(g.event_info(e)));
  for (int x = 0; x < g.states(); ++x) r.add_state(g.state_name(x), g.initial(x), g.marked(x));
  for (int x = 0; x < g.states(); ++x)
    for (const auto& [e, y] : g.out(x)) r.add_transition(x, e, y);
  return r;
}

bool cells_unsafe(const MultiFollowerProblem& p, const Eigen::Vector2d& shift, int i, int j) {
  const double need = p.separation_m + 2 * p.position_uncertainty_m;
  return formation::cell_separation_lower_bound(p.partition, cell_of_index(p.partition, i), shift, cell_of_index(p.partition, j), p.resolution_m) <
         need;
}

std::vector<char> unsafe_cells(const MultiFollowerProblem& p, const Eigen::Vector2d& shift) {
  const int n = p.partition.cell_count();
  std::vector<char> unsafe(static_cast<std::size_t>(n) * n);
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j) unsafe[static_cast<std::size_t>(i) * n + j] = cells_unsafe(p, shift, i, j);
  return unsafe;
}

struct Follower {
  Automaton plant, spec;
  std::vector<std::vector<int>> occ;
};

std::vector<Follower> followers(const MultiFollowerProblem& p, const CellGraph& g) {
  std::vector<Follower> f;
  for (std::size_t k = 1; k <= p.offsets.size(); ++k) {
    const std::string pre = follower_prefix(static_cast<int>(k));
    Follower v{follower_plant(g, pre), follower_specification(g, pre, p.alarm_memory), {}};
    v.occ = occupancy(g, v.plant, pre);
    f.push_back(std::move(v));
  }
  return f;
}

// Safe_kl as a sub-automaton of G_k || G_l, and the count of unsafe cell pairs.
std::pair<Automaton, int> pair_safety(const MultiFollowerProblem& p, const CellGraph& g, const Follower& a,
                                      const Follower& b, const Eigen::Vector2d& shift) {
  const int n = static_cast<int>(g.names.size());
  const std::vector<char> unsafe = unsafe_cells(p, shift);
  const int count = static_cast<int>(std::count(unsafe.begin(), unsafe.end(), 1));
  const Product prod = synchronous_product(a.plant, b.plant);
  std::vector<bool> keep(prod.g.states(), true);
  for (int s = 0; s < prod.g.states(); ++s) {
    const auto [x, y] = prod.pair_of[s];
    for (int i : a.occ[x])
      for (int j : b.occ[y]) keep[s] = keep[s] && !unsafe[static_cast<std::size_t>(i) * n + j];
  }
  Automaton safe = restrict_to(prod.g, keep);
  return {std::move(safe), count};
}

void check_pair(int n, int k, int l, const char* what) {
  if (k < 1 || l < 1 || k > n || l > n || k == l)
    throw std::invalid_argument(std::string(what) + ": followers " + std::to_string(k) + " and " + std::to_string(l) + " of " + std::to_string(n));
}

bool horizons_apart(const MultiFollowerProblem& p, const Eigen::Vector2d& shift) {
  return shift.norm() - 2 * p.partition.horizon_radius() >= p.separation_m + 2 * p.position_uncertainty_m;
}

}  // namespace

Automaton follower_plant(const CellGraph& g, const std::string& prefix) {
  return with_start(with_prefix(formation_plant(g), prefix), prefix, prefix);
}

Automaton follower_specification(const CellGraph& g, const std::string& prefix, bool alarm_memory) {
  Automaton rule = with_start(with_prefix(region_rule_specification(g), prefix), prefix, prefix + "K_F:");
  if (!alarm_memory) return rule;
  return parallel(rule, with_prefix(alarm_memory_specification(g), prefix));
}

int accepted_start_pairs(const PairSupervisor& p) {
  const Automaton& s = p.supervisor;
  const std::string first = follower_prefix(p.k) + "start>", second = follower_prefix(p.l) + "start>";
  int x0 = 0, n = 0;
  while (x0 < s.states() && !s.initial(x0)) ++x0;
  if (x0 == s.states()) return 0;
  for (const auto& [e, y] : s.out(x0))
    if (s.event_info(e).name.rfind(first, 0) == 0)
      for (const auto& [e2, z] : s.out(y)) n += s.event_info(e2).name.rfind(second, 0) == 0;
  return n;
}

std::vector<Automaton> LocalModularSupervisors::components() const {
  std::vector<Automaton> c = follower;
  for (const auto& p : pairs) c.push_back(p.supervisor);
  return c;
}

namespace {

// Every S_k, and every pair either apart or, when `synthesise` is false, named with no supervisor.
LocalModularSupervisors supervisors(const MultiFollowerProblem& p, bool synthesise) {
  validate(p);
  const CellGraph g = cell_graph(p.partition);
  const std::vector<Follower> f = followers(p, g);
  const int n = static_cast<int>(f.size());
  LocalModularSupervisors out;
  for (int k = 0; k < n; ++k) {
    out.follower.push_back(supcon(f[k].plant, f[k].spec));
    if (out.follower.back().states() == 0)
      throw std::invalid_argument("follower " + std::to_string(k + 1) + ": its supervisor is empty");
  }
  for (int k = 0; k < n; ++k)
    for (int l = k + 1; l < n; ++l) {
      const Eigen::Vector2d shift = p.offsets[k] - p.offsets[l];
      if (horizons_apart(p, shift)) {
        out.apart.emplace_back(k + 1, l + 1);
        continue;
      }
      if (!synthesise) {
        out.pairs.push_back({k + 1, l + 1, {}, 0});
        continue;
      }
      Automaton s;
      int unsafe = 0;
      if (p.policy == MultiFollowerProblem::Policy::Symmetric) {
        auto [safe, n_unsafe] = pair_safety(p, g, f[k], f[l], shift);
        unsafe = n_unsafe;
        s = supcon(parallel(f[k].plant, f[l].plant), parallel(safe, parallel(f[k].spec, f[l].spec)));
      } else {
        // Follower k as the pair's plant sees it: its own closed loop, every event uncontrollable.
        const Follower k_closed{relabelled(out.follower[k], [](const EventInfo&) { return false; }), {},
                                occupancy_of_supervisor(g, out.follower[k], follower_prefix(k + 1))};
        auto [safe, n_unsafe] = pair_safety(p, g, k_closed, f[l], shift);
        unsafe = n_unsafe;
        // ... and back to the events' own controllability, so that it composes with S_k.
        s = relabelled(supcon(parallel(k_closed.plant, f[l].plant), parallel(safe, f[l].spec)), [&](const EventInfo& e) {
          const auto o = f[k].plant.event(e.name);
          return o ? f[k].plant.event_info(*o).controllable : e.controllable;
        });
      }
      if (s.states() == 0)
        throw std::invalid_argument("followers " + std::to_string(k + 1) + " and " + std::to_string(l + 1) +
                                    ": the pair supervisor is empty (slots " +
                                    std::to_string(shift.norm()) + " m apart cannot keep " +
                                    std::to_string(p.separation_m) + " m plus the uncertainty)");
      out.pairs.push_back({k + 1, l + 1, std::move(s), unsafe});
    }
  return out;
}

}  // namespace

LocalModularSupervisors local_modular_supervisors(const MultiFollowerProblem& p) { return supervisors(p, true); }

LocalModularSupervisors own_supervisors(const MultiFollowerProblem& p) { return supervisors(p, false); }

std::vector<std::vector<int>> follower_occupancy(const MultiFollowerProblem& p, const Automaton& s_k, int k) {
  return occupancy_of_supervisor(cell_graph(p.partition), s_k, follower_prefix(k));
}

std::vector<char> unsafe_cell_pairs(const MultiFollowerProblem& p, int k, int l) {
  validate(p);
  const int n = static_cast<int>(p.offsets.size());
  check_pair(n, k, l, "unsafe_cell_pairs");
  return unsafe_cells(p, p.offsets[static_cast<std::size_t>(k - 1)] - p.offsets[static_cast<std::size_t>(l - 1)]);
}

UnsafeCellPairsOnDemand::UnsafeCellPairsOnDemand(const MultiFollowerProblem& p, const Eigen::Vector2d& shift) : p_(&p), shift_(shift) {
  validate(p);
  if (!shift.allFinite()) throw std::invalid_argument("UnsafeCellPairsOnDemand: shift is not finite");
  const std::size_t n = static_cast<std::size_t>(p.partition.cell_count());
  known_.assign(n * n, -1);
}

bool UnsafeCellPairsOnDemand::operator()(int i, int j) {
  const std::size_t n = static_cast<std::size_t>(p_->partition.cell_count());
  if (i < 0 || j < 0 || static_cast<std::size_t>(i) >= n || static_cast<std::size_t>(j) >= n)
    throw std::out_of_range("UnsafeCellPairsOnDemand: cell " + std::to_string(i) + ", " + std::to_string(j) + " of " + std::to_string(n));
  signed char& k = known_[static_cast<std::size_t>(i) * n + static_cast<std::size_t>(j)];
  if (k < 0) k = cells_unsafe(*p_, shift_, i, j) ? 1 : 0;
  return k == 1;
}

bool horizons_apart_for_shift(const MultiFollowerProblem& p, const Eigen::Vector2d& shift) {
  validate(p);
  return horizons_apart(p, shift);
}

Automaton pair_safety_specification(const MultiFollowerProblem& p, int k, int l) {
  validate(p);
  const int n = static_cast<int>(p.offsets.size());
  check_pair(n, k, l, "pair_safety_specification");
  const CellGraph g = cell_graph(p.partition);
  const std::vector<Follower> f = followers(p, g);
  return pair_safety(p, g, f[static_cast<std::size_t>(k - 1)], f[static_cast<std::size_t>(l - 1)],
                     p.offsets[static_cast<std::size_t>(k - 1)] - p.offsets[static_cast<std::size_t>(l - 1)]).first;
}

Automaton started_in(const Automaton& s_k, int k, const std::vector<formation::CellIndex>& starts) {
  std::vector<std::string> keep;
  for (const auto& c : starts) keep.push_back(follower_prefix(k) + "start>" + region_name(c));
  Automaton r;
  for (int e = 0; e < s_k.events(); ++e) r.add_event(s_k.event_info(e).name, s_k.event_info(e).controllable);
  for (int x = 0; x < s_k.states(); ++x) r.add_state(s_k.state_name(x), s_k.initial(x), s_k.marked(x));
  for (int x = 0; x < s_k.states(); ++x)
    for (const auto& [e, y] : s_k.out(x)) {
      const std::string& name = s_k.event_info(e).name;
      if (s_k.initial(x) && name.find(":start>") != std::string::npos && std::find(keep.begin(), keep.end(), name) == keep.end()) continue;
      r.add_transition(x, e, y);
    }
  return restrict_to(r, accessible_states(r));
}

Automaton monolithic_supervisor(const MultiFollowerProblem& p) {
  validate(p);
  const CellGraph g = cell_graph(p.partition);
  const std::vector<Follower> f = followers(p, g);
  Automaton plant = f[0].plant, spec = f[0].spec;
  for (std::size_t k = 1; k < f.size(); ++k) {
    plant = parallel(plant, f[k].plant);
    spec = parallel(spec, f[k].spec);
  }
  for (std::size_t k = 0; k < f.size(); ++k)
    for (std::size_t l = k + 1; l < f.size(); ++l) {
      const Eigen::Vector2d shift = p.offsets[k] - p.offsets[l];
      if (!horizons_apart(p, shift)) spec = parallel(spec, pair_safety(p, g, f[k], f[l], shift).first);
    }
  return supcon(plant, spec);
}

}  // namespace hfc::des
