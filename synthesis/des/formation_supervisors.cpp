#include "synthesis/des/formation_supervisors.hpp"

#include <functional>

namespace hfc::des {

using formation::CellIndex;
using formation::PolarPartition;

std::string region_name(const CellIndex& c) { return "R(" + std::to_string(c.ring) + "," + std::to_string(c.sector) + ")"; }

std::string detection_name(const CellIndex& a, const CellIndex& b) {
  return "d(" + std::to_string(a.ring) + "," + std::to_string(a.sector) + ">" + std::to_string(b.ring) + "," +
         std::to_string(b.sector) + ")";
}

namespace {

const char* kControllable[] = {"C0", "Cr+", "Cr-", "Ctheta+", "Ctheta-"};

struct Move {
  const char* label;
  int dr, dtheta;
};
const Move kMoves[] = {{"Cr+", 1, 0}, {"Cr-", -1, 0}, {"Ctheta+", 0, 1}, {"Ctheta-", 0, -1}};

// The full event set: the commands, the alarm, and one detection per pair of
// cells adjacent across an edge the plant can be driven through.
void add_events(Automaton& g, const PolarPartition& p) {
  for (const char* e : kControllable) g.add_event(e, true);
  g.add_event("C", false);
  for (int i = 1; i <= p.rings(); ++i)
    for (int j = 1; j <= p.sectors(); ++j)
      for (const Move& m : kMoves) {
        const CellIndex b = p.across({i, j}, m.dr, m.dtheta);
        if (b.ring != 0) g.add_event(detection_name({i, j}, b), false);
      }
}

// Adds, for every region, the states "<prefix>R(i,j)" and, for every command
// `allowed` admits there, the detection state "<prefix>d(...)" and its transitions.
void add_moves(Automaton& g, const PolarPartition& p, const std::string& prefix,
               const std::function<bool(const CellIndex&, const Move&)>& allowed, bool initial, bool all_marked,
               const std::string& region_prefix) {
  for (int i = 1; i <= p.rings(); ++i)
    for (int j = 1; j <= p.sectors(); ++j) {
      const CellIndex a{i, j};
      const int from = *g.state(region_prefix + region_name(a));
      for (const Move& m : kMoves) {
        const CellIndex b = p.across(a, m.dr, m.dtheta);
        if (b.ring == 0 || !allowed(a, m)) continue;
        const std::string d = detection_name(a, b);
        auto ds = g.state(prefix + d);
        if (!ds) ds = g.add_state(prefix + d, false, all_marked);
        g.add_transition(from, *g.event(m.label), *ds);
        g.add_transition(*ds, *g.event(d), *g.state(region_prefix + region_name(b)));
      }
    }
  (void)initial;
}

}  // namespace

Automaton formation_plant(const PolarPartition& p) {
  Automaton g;
  add_events(g, p);
  for (int i = 1; i <= p.rings(); ++i)
    for (int j = 1; j <= p.sectors(); ++j) g.add_state(region_name({i, j}), true, i == 1);
  for (int i = 1; i <= p.rings(); ++i)
    for (int j = 1; j <= p.sectors(); ++j) {
      const int x = *g.state(region_name({i, j}));
      g.add_transition(x, *g.event("C0"), x);
      if (i != 1) g.add_transition(x, *g.event("C"), x);  // the alarm: no collision possible at the target ring
    }
  // alpha's restrictions come from `across`: no C_r^- in ring 1, no C_r^+ at the horizon.
  add_moves(g, p, "", [](const CellIndex&, const Move&) { return true; }, true, false, "");
  return g;
}

Automaton reach_keep_supervisor(const PolarPartition& p) {
  Automaton s;
  add_events(s, p);
  const std::string pre = "S_F:";
  for (int i = 1; i <= p.rings(); ++i)
    for (int j = 1; j <= p.sectors(); ++j) s.add_state(pre + region_name({i, j}), true, true);
  for (int i = 1; i <= p.rings(); ++i)
    for (int j = 1; j <= p.sectors(); ++j) {
      const int x = *s.state(pre + region_name({i, j}));
      if (i == 1) s.add_transition(x, *s.event("C0"), x);  // keep the formation
      else s.add_transition(x, *s.event("C"), x);          // the alarm is S_C's business
    }
  // Reach: C_r^- outside ring 1; the turn C_theta^+ is allowed for S_C's sake.
  add_moves(s, p, pre,
            [](const CellIndex& a, const Move& m) {
              return a.ring > 1 && (std::string(m.label) == "Cr-" || std::string(m.label) == "Ctheta+");
            },
            true, true, pre);
  return s;
}

Automaton collision_supervisor(const PolarPartition& p) {
  Automaton s;
  add_events(s, p);
  const std::string normal = "S_C:", alarmed = "S_C:alarm:";
  for (int i = 1; i <= p.rings(); ++i)
    for (int j = 1; j <= p.sectors(); ++j) {
      s.add_state(normal + region_name({i, j}), true, true);
      s.add_state(alarmed + region_name({i, j}), false, true);
    }
  for (int i = 1; i <= p.rings(); ++i)
    for (int j = 1; j <= p.sectors(); ++j) {
      const CellIndex a{i, j};
      const int n = *s.state(normal + region_name(a)), al = *s.state(alarmed + region_name(a));
      s.add_transition(n, *s.event("C0"), n);
      if (i == 1) continue;
      s.add_transition(n, *s.event("C"), al);
      s.add_transition(al, *s.event("C"), al);  // a repeated alarm changes nothing
      // Normal: any command but the turn; alarmed: only the turn, then back to normal.
      for (const Move& m : kMoves) {
        const CellIndex b = p.across(a, m.dr, m.dtheta);
        if (b.ring == 0) continue;
        const std::string d = detection_name(a, b);
        const bool turn = std::string(m.label) == "Ctheta+";
        const std::string prefix = turn ? alarmed : normal;
        const int from = turn ? al : n;
        auto ds = s.state(prefix + d);
        if (!ds) ds = s.add_state(prefix + d, false, true);
        s.add_transition(from, *s.event(m.label), *ds);
        s.add_transition(*ds, *s.event(d), *s.state(normal + region_name(b)));
      }
    }
  // Ring 1 cells are entered from ring 2 in normal mode; their detection
  // states exist through the loop above.
  return s;
}

std::vector<std::pair<int, int>> region_coupling(const Automaton& g, const Automaton& s, const std::string& prefix) {
  std::vector<std::pair<int, int>> u;
  for (int x = 0; x < g.states(); ++x) {
    if (!g.initial(x)) continue;
    const std::string name = g.state_name(x);
    const std::string region = name.substr(0, name.find('|'));
    const auto y = s.state(prefix + region);
    if (y) u.emplace_back(x, *y);
  }
  return u;
}

Automaton formation_closed_loop(const PolarPartition& p) {
  const Automaton g = formation_plant(p), sf = reach_keep_supervisor(p), sc = collision_supervisor(p);
  const Automaton gf = parallel(g, sf, region_coupling(g, sf, "S_F:"));
  return parallel(gf, sc, region_coupling(gf, sc, "S_C:"));
}

}  // namespace hfc::des
