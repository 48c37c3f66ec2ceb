#include "synthesis/des/formation_supervisors.hpp"

#include <functional>
#include <set>

namespace hfc::des {

using formation::CellIndex;
using formation::PolarPartition;
using formation::SphericalCellIndex;
using formation::SphericalPartition;

std::string region_name(const CellIndex& c) { return "R(" + std::to_string(c.ring) + "," + std::to_string(c.sector) + ")"; }
std::string region_name(const SphericalCellIndex& c) {
  return "R(" + std::to_string(c.ring) + "," + std::to_string(c.sector) + "," + std::to_string(c.cone) + ")";
}
std::string detection_name(const std::string& a, const std::string& b) { return "d(" + a.substr(2, a.size() - 3) + ">" + b.substr(2, b.size() - 3) + ")"; }
std::string detection_name(const CellIndex& a, const CellIndex& b) { return detection_name(region_name(a), region_name(b)); }

CellGraph cell_graph(const PolarPartition& p) {
  CellGraph g;
  g.labels = {"C0", "Cr+", "Cr-", "Ctheta+", "Ctheta-"};
  auto index = [&](const CellIndex& c) { return (c.ring - 1) * p.sectors() + (c.sector - 1); };
  for (int i = 1; i <= p.rings(); ++i)
    for (int j = 1; j <= p.sectors(); ++j) {
      g.names.push_back(region_name(CellIndex{i, j}));
      g.ring.push_back(i);
      std::vector<CellGraph::Move> m;
      // alpha's restrictions come from `across`: no C_r^- in ring 1, none beyond the horizon.
      for (const auto& [label, dr, dt] : {std::tuple{"Cr+", 1, 0}, {"Cr-", -1, 0}, {"Ctheta+", 0, 1}, {"Ctheta-", 0, -1}}) {
        const CellIndex b = p.across({i, j}, dr, dt);
        if (b.ring != 0) m.push_back({label, index(b)});
      }
      g.moves.push_back(std::move(m));
    }
  return g;
}

CellGraph cell_graph(const SphericalPartition& p) {
  CellGraph g;
  g.labels = {"C0", "Cr+", "Cr-", "Ctheta+", "Ctheta-", "Cphi+", "Cphi-"};
  const int S = p.sectors(), K = p.cones();
  auto index = [&](int i, int j, int k) { return ((i - 1) * S + (j - 1)) * K + (k - 1); };
  for (int i = 1; i <= p.rings(); ++i)
    for (int j = 1; j <= S; ++j)
      for (int k = 1; k <= K; ++k) {
        g.names.push_back(region_name(SphericalCellIndex{i, j, k}));
        g.ring.push_back(i);
        std::vector<CellGraph::Move> m;
        if (i < p.rings()) m.push_back({"Cr+", index(i + 1, j, k)});
        if (i > 1) m.push_back({"Cr-", index(i - 1, j, k)});
        m.push_back({"Ctheta+", index(i, j == S ? 1 : j + 1, k)});
        m.push_back({"Ctheta-", index(i, j == 1 ? S : j - 1, k)});
        if (k < K) m.push_back({"Cphi+", index(i, j, k + 1)});
        if (k > 1) m.push_back({"Cphi-", index(i, j, k - 1)});
        g.moves.push_back(std::move(m));
      }
  return g;
}

std::vector<DetectionEvent> detection_events(const CellGraph& g) {
  std::vector<DetectionEvent> v;
  std::set<std::pair<int, int>> seen;
  auto add = [&](int from, int to) {
    if (seen.emplace(from, to).second) v.push_back({detection_name(g.names[from], g.names[to]), from, to});
  };
  for (std::size_t c = 0; c < g.names.size(); ++c)
    for (const auto& m : g.moves[c]) add(static_cast<int>(c), m.to);
  // The keep elements' crossings (add_keep): into each ring-1 cell from any other.
  for (std::size_t d = 0; d < g.names.size(); ++d)
    if (g.ring[d] == 1) v.push_back({keep_entry_name(g.names[d]), -1, static_cast<int>(d)});
  return v;
}

std::string keep_entry_name(const std::string& region) { return "d(*>" + region.substr(2); }

namespace {

void add_events(Automaton& a, const CellGraph& g) {
  for (const auto& l : g.labels) a.add_event(l, true);
  a.add_event("C", false);
  for (const DetectionEvent& d : detection_events(g)) a.add_event(d.name, false);
}

// For every move `allowed` admits from region c: "<prefix>R" --label--> "<prefix>d(..)" --d(..)--> "<prefix_to>R'".
void add_move(Automaton& a, const CellGraph& g, std::size_t c, const CellGraph::Move& m, int from,
              const std::string& detection_prefix, const std::string& region_prefix) {
  const std::string d = detection_name(g.names[c], g.names[m.to]);
  auto ds = a.state(detection_prefix + d);
  if (!ds) ds = a.add_state(detection_prefix + d, false, true);
  a.add_transition(from, *a.event(m.label), *ds);
  a.add_transition(*ds, *a.event(d), *a.state(region_prefix + g.names[m.to]));
}

// Keeping the formation under estimation error: the follower flies C0 on its
// estimate, which drifts with the GPS error however the true position is held,
// and every cell of ring 1 has the centre as a vertex, where C0's value is zero
// and so is its margin against that drift. After C0 in a ring-1 region the plant
// therefore sits in its keep element, marked (the formation is kept), from
// which the estimate may be confirmed in any other cell of ring 1 (the
// uncontrollable d(*>1,j'), one event per cell it enters, so that ring 1's
// S cells cost S events, not S(S-1)): every one shares the centre vertex with it, and an
// estimate near the centre passes through several cells within one detection
// delay. Leaving ring 1 stays outside the model. This over-approximates the
// noise-free model (where C0 makes each cell invariant, Corollary 2), so every
// supervisor verified on it holds for both.
std::string keep_name(const std::string& region) { return "keep" + region.substr(1); }

void add_keep(Automaton& a, const CellGraph& g, std::size_t c, int from, const std::string& prefix) {
  const int k = a.add_state(prefix + keep_name(g.names[c]), false, true);
  a.add_transition(from, *a.event("C0"), k);
  for (std::size_t d = 0; d < g.names.size(); ++d)
    if (d != c && g.ring[d] == 1) a.add_transition(k, *a.event(keep_entry_name(g.names[d])), *a.state(prefix + g.names[d]));
}

}  // namespace

std::string keep_element_name(const std::string& region) { return keep_name(region); }

Automaton formation_plant(const CellGraph& g) {
  Automaton a;
  add_events(a, g);
  for (std::size_t c = 0; c < g.names.size(); ++c) a.add_state(g.names[c], true, g.ring[c] == 1);
  for (std::size_t c = 0; c < g.names.size(); ++c) {
    const int x = static_cast<int>(c);
    if (g.ring[c] != 1) {
      a.add_transition(x, *a.event("C0"), x);
      a.add_transition(x, *a.event("C"), x);  // no collision alarm in the target ring
    }
    for (const auto& m : g.moves[c]) add_move(a, g, c, m, x, "", "");
  }
  for (int x = static_cast<int>(g.names.size()); x < a.states(); ++x) a.set_marked(x, false);  // detection states
  for (std::size_t c = 0; c < g.names.size(); ++c)
    if (g.ring[c] == 1) add_keep(a, g, c, static_cast<int>(c), "");
  return a;
}

Automaton reach_keep_supervisor(const CellGraph& g) {
  Automaton s;
  add_events(s, g);
  const std::string pre = "S_F:";
  for (const auto& n : g.names) s.add_state(pre + n, true, true);
  for (std::size_t c = 0; c < g.names.size(); ++c) {
    const int x = *s.state(pre + g.names[c]);
    if (g.ring[c] == 1) {
      add_keep(s, g, c, x, pre);  // keep the formation
      continue;
    }
    s.add_transition(x, *s.event("C"), x);  // the alarm is S_C's business
    for (const auto& m : g.moves[c])        // reach: C_r^-; the turn is allowed for S_C's sake
      if (m.label == "Cr-" || m.label == "Ctheta+") add_move(s, g, c, m, x, pre, pre);
  }
  return s;
}

Automaton collision_supervisor(const CellGraph& g) {
  Automaton s;
  add_events(s, g);
  const std::string normal = "S_C:", alarmed = "S_C:alarm:";
  for (const auto& n : g.names) {
    s.add_state(normal + n, true, true);
    s.add_state(alarmed + n, false, true);
  }
  for (std::size_t c = 0; c < g.names.size(); ++c) {
    const int n = *s.state(normal + g.names[c]), al = *s.state(alarmed + g.names[c]);
    if (g.ring[c] == 1) {
      add_keep(s, g, c, n, normal);
      continue;
    }
    s.add_transition(n, *s.event("C0"), n);
    s.add_transition(n, *s.event("C"), al);
    s.add_transition(al, *s.event("C"), al);  // a repeated alarm changes nothing
    // Normal: any command but the turn; alarmed: only the turn, then back to normal.
    for (const auto& m : g.moves[c]) {
      const bool turn = m.label == "Ctheta+";
      add_move(s, g, c, m, turn ? al : n, turn ? alarmed : normal, normal);
    }
  }
  return s;
}

std::vector<std::pair<int, int>> region_coupling(const Automaton& g, const Automaton& s, const std::string& prefix) {
  std::vector<std::pair<int, int>> u;
  for (int x = 0; x < g.states(); ++x) {
    if (!g.initial(x)) continue;
    const std::string name = g.state_name(x);
    if (const auto y = s.state(prefix + name.substr(0, name.find('|')))) u.emplace_back(x, *y);
  }
  return u;
}

Automaton formation_closed_loop(const CellGraph& g) {
  const Automaton plant = formation_plant(g), sf = reach_keep_supervisor(g), sc = collision_supervisor(g);
  const Automaton gf = parallel(plant, sf, region_coupling(plant, sf, "S_F:"));
  return parallel(gf, sc, region_coupling(gf, sc, "S_C:"));
}

Automaton region_rule_specification(const CellGraph& cg) {
  const Automaton g = formation_plant(cg);
  Automaton s;
  for (int e = 0; e < g.events(); ++e) s.add_event(g.event_info(e).name, g.event_info(e).controllable);
  for (int x = 0; x < g.states(); ++x) s.add_state("K_F:" + g.state_name(x), g.initial(x), true);
  const int n_regions = static_cast<int>(cg.names.size());
  for (int x = 0; x < g.states(); ++x)
    for (const auto& [e, y] : g.out(x)) {
      const std::string& name = g.event_info(e).name;
      if (x < n_regions && g.event_info(e).controllable) {
        const bool ring1 = cg.ring[x] == 1;
        if (ring1 ? name != "C0" : (name != "Cr-" && name != "Ctheta+")) continue;
      }
      s.add_transition(x, e, y);
    }
  return s;
}

Automaton alarm_memory_specification(const CellGraph& cg) {
  Automaton s;
  add_events(s, cg);
  const int calm = s.add_state("K_C:calm", true, true), alarmed = s.add_state("K_C:alarmed", false, true);
  for (int e = 0; e < s.events(); ++e) {
    const auto& info = s.event_info(e);
    if (info.name == "C") {
      s.add_transition(calm, e, alarmed);
      s.add_transition(alarmed, e, alarmed);
    } else if (info.name == "Ctheta+") {
      s.add_transition(alarmed, e, calm);
    } else {
      s.add_transition(calm, e, calm);
      if (!info.controllable) s.add_transition(alarmed, e, alarmed);
    }
  }
  return s;
}

Automaton formation_supcon(const CellGraph& cg) {
  const Automaton g = formation_plant(cg);
  const Automaton kf = region_rule_specification(cg), kc = alarm_memory_specification(cg);
  const Automaton spec = parallel(kf, kc, [&] {
    std::vector<std::pair<int, int>> v;
    for (int x = 0; x < kf.states(); ++x)
      if (kf.initial(x)) v.emplace_back(x, 0);
    return v;
  }());
  std::vector<std::pair<int, int>> w;  // Upsilon: region x with the rule's copy of x, memory calm
  for (int x = 0; x < g.states(); ++x)
    if (g.initial(x)) w.emplace_back(x, *spec.state("K_F:" + g.state_name(x) + "|K_C:calm"));
  return supcon(g, spec, w);
}

}  // namespace hfc::des
