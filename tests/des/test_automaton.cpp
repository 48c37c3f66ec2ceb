// The DES library on textbook cases, and the thesis's formation supervisors:
// controllable, nonblocking, every initial region reaches ring 1, and the alarm
// is always answered by the turn C_theta^+.
#include <gtest/gtest.h>

#include <random>

#include "analysis/des_verification.hpp"
#include "des/textbook_supcon.hpp"
#include "synthesis/des/automaton.hpp"
#include "synthesis/des/formation_supervisors.hpp"

namespace hfc::des {
namespace {

using formation::CellIndex;
using formation::CountConvention;
using formation::PolarPartition;

// A machine: idle --start(c)--> working --finish(u)--> idle, --break(u)--> down --repair(c)--> idle.
Automaton machine() {
  Automaton m;
  const int start = m.add_event("start", true), finish = m.add_event("finish", false);
  const int brk = m.add_event("break", false), repair = m.add_event("repair", true);
  const int idle = m.add_state("idle", true, true), work = m.add_state("working"), down = m.add_state("down");
  m.add_transition(idle, start, work);
  m.add_transition(work, finish, idle);
  m.add_transition(work, brk, down);
  m.add_transition(down, repair, idle);
  return m;
}

TEST(Automaton, BadDefinitionsAreNamed) {
  Automaton m = machine();
  EXPECT_THROW(m.add_state("idle"), std::invalid_argument);
  EXPECT_THROW(m.add_event("start", true), std::invalid_argument);
  try {
    m.add_transition(*m.state("idle"), *m.event("start"), *m.state("down"));
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("nondeterminism: \"idle\" --start--> both \"working\" and \"down\""),
              std::string::npos)
        << e.what();
  }
}

TEST(Automaton, AccessibleCoaccessibleTrim) {
  Automaton m = machine();
  const int dead = m.add_state("dead");  // unreachable
  m.add_transition(dead, *m.event("repair"), *m.state("idle"));
  const int trap = m.add_state("trap");  // reachable, blocking
  m.add_transition(*m.state("down"), *m.event("start"), trap);
  EXPECT_FALSE(accessible_states(m)[dead]);
  EXPECT_FALSE(coaccessible_states(m)[trap]);
  EXPECT_FALSE(is_nonblocking(m));
  const Automaton t = trim(m);
  EXPECT_EQ(t.states(), 3);
  EXPECT_TRUE(is_nonblocking(t));
}

TEST(Automaton, ControllabilityAndSupCon) {
  const Automaton plant = machine();
  // A specification forbidding breakdowns is uncontrollable: "break" cannot be disabled.
  Automaton no_break;
  for (int e = 0; e < plant.events(); ++e) no_break.add_event(plant.event_info(e).name, plant.event_info(e).controllable);
  const int a = no_break.add_state("a", true, true), b = no_break.add_state("b", false, true);
  no_break.add_transition(a, *no_break.event("start"), b);
  no_break.add_transition(b, *no_break.event("finish"), a);
  const ControllabilityVerdict v = check_controllability(plant, no_break);
  EXPECT_FALSE(v.controllable);
  ASSERT_EQ(v.violations.size(), 1u);
  EXPECT_NE(v.violations[0].find("uncontrollable event \"break\""), std::string::npos) << v.violations[0];
  // SupCon repairs it: the only controllable nonblocking sublanguage never starts.
  const Automaton s = supcon(plant, no_break);
  EXPECT_TRUE(check_controllability(plant, s).controllable);
  EXPECT_TRUE(is_nonblocking(s));
  EXPECT_EQ(s.states(), 1);
  EXPECT_TRUE(s.out(0).empty());
  // The plant itself is a controllable, nonblocking specification of itself.
  EXPECT_TRUE(check_controllability(plant, plant).controllable);
  EXPECT_TRUE(language_equal(supcon(plant, plant), plant, true));
}

// A random deterministic automaton over `events` (names starting with 'u' uncontrollable).
Automaton random_automaton(std::mt19937& rng, const std::vector<std::string>& events, int max_states) {
  std::uniform_int_distribution<int> n_states(1, max_states), coin(0, 99);
  Automaton g;
  for (const auto& e : events) g.add_event(e, e[0] != 'u');
  const int n = n_states(rng);
  for (int x = 0; x < n; ++x) g.add_state(std::to_string(x), x == 0, coin(rng) < 30);
  std::uniform_int_distribution<int> pick(0, n - 1);
  for (int x = 0; x < n; ++x)
    for (int e = 0; e < g.events(); ++e)
      if (coin(rng) < 50) g.add_transition(x, e, pick(rng));
  return g;
}

TEST(Automaton, SupConEqualsTheTextbookIterationOnRandomPlantsAndSpecifications) {
  std::mt19937 rng(7);
  int nonempty = 0, restricted = 0;
  for (int trial = 0; trial < 2000; ++trial) {
    const Automaton plant = random_automaton(rng, {"a", "b", "u", "v"}, 8);
    const Automaton spec = random_automaton(rng, {"a", "b", "u", "v"}, 6);
    const Automaton fast = supcon(plant, spec), slow = testing::textbook_supcon(plant, spec);
    ASSERT_EQ(fast.states(), slow.states()) << trial;
    ASSERT_EQ(fast.transitions(), slow.transitions()) << trial;
    for (int x = 0; x < fast.states(); ++x) {
      ASSERT_EQ(fast.state_name(x), slow.state_name(x)) << trial;
      ASSERT_EQ(fast.marked(x), slow.marked(x)) << trial;
    }
    if (fast.states() > 0) {
      ++nonempty;
      EXPECT_TRUE(language_equal(fast, slow, true)) << trial;
      EXPECT_TRUE(check_controllability(plant, fast).controllable) << trial;
      EXPECT_TRUE(is_nonblocking(fast)) << trial;
      restricted += fast.states() < synchronous_product(plant, spec).g.states();
    }
  }
  // The cases are not all trivial: some supervisors exist, and some of those cut the product.
  EXPECT_GT(nonempty, 100);
  EXPECT_GT(restricted, 50);
}

TEST(Automaton, ParallelCompositionSynchronisesSharedEventsOnly) {
  Automaton a, b;
  a.add_event("x", true);
  a.add_event("s", true);
  b.add_event("y", true);
  b.add_event("s", true);
  const int a0 = a.add_state("a0", true, true), a1 = a.add_state("a1", false, true);
  const int b0 = b.add_state("b0", true, true), b1 = b.add_state("b1", false, true);
  a.add_transition(a0, 0, a1);   // x private to a
  a.add_transition(a1, 1, a0);   // s shared
  b.add_transition(b0, 0, b1);   // y private to b
  b.add_transition(b1, 1, b0);   // s shared
  const Automaton p = parallel(a, b);
  EXPECT_EQ(p.states(), 4);            // x and y interleave
  const int both = *p.state("a1|b1");
  EXPECT_TRUE(p.next(both, *p.event("s")).has_value());
  EXPECT_FALSE(p.next(*p.state("a1|b0"), *p.event("s")).has_value());  // s needs both
  EXPECT_TRUE(language_included(p, p));
}

class FormationSupervisors : public ::testing::TestWithParam<std::tuple<double, int, int>> {};

TEST_P(FormationSupervisors, AreControllableNonblockingAndAnswerTheAlarm) {
  const auto [R, nr, nt] = GetParam();
  const PolarPartition p(R, nr, nt, CountConvention::Cells);
  const Automaton g = formation_plant(p), sf = reach_keep_supervisor(p), sc = collision_supervisor(p);
  // Regions, plus one detection state per command with a neighbour: C_theta^+-
  // everywhere, C_r^+ outside the outer ring, C_r^- outside ring 1; and one
  // keep element per ring-1 region.
  EXPECT_EQ(g.states(), p.cell_count() + 2 * p.cell_count() + 2 * (p.cell_count() - p.sectors()) + p.sectors());
  // Keeping the formation: C0 in R(1,j) leads to keep(1,j), marked, from which
  // the estimate may be confirmed in any other ring-1 cell and nowhere else.
  for (int j = 1; j <= p.sectors(); ++j) {
    const std::string r = region_name(CellIndex{1, j});
    const int k = *g.state(keep_element_name(r));
    EXPECT_EQ(g.next(*g.state(r), *g.event("C0")), k);
    EXPECT_TRUE(g.marked(k));
    ASSERT_EQ(g.out(k).size(), static_cast<std::size_t>(p.sectors() - 1)) << r;
    for (const auto& [e, y] : g.out(k)) {
      EXPECT_FALSE(g.event_info(e).controllable);
      EXPECT_EQ(g.event_info(e).name, keep_entry_name(g.state_name(y)));
      EXPECT_EQ(g.state_name(y).rfind("R(1,", 0), 0u) << g.event_info(e).name;
      EXPECT_NE(y, *g.state(r));
    }
  }
  const ControllabilityVerdict vf = check_controllability(g, sf, region_coupling(g, sf, "S_F:"));
  const ControllabilityVerdict vc = check_controllability(g, sc, region_coupling(g, sc, "S_C:"));
  EXPECT_TRUE(vf.controllable) << (vf.violations.empty() ? "" : vf.violations[0]);
  EXPECT_TRUE(vc.controllable) << (vc.violations.empty() ? "" : vc.violations[0]);
  const Automaton cl = formation_closed_loop(p);
  EXPECT_TRUE(is_nonblocking(cl));
  const auto co = coaccessible_states(cl);
  int initial = 0;
  for (int x = 0; x < cl.states(); ++x) {
    if (!cl.initial(x)) continue;
    ++initial;
    EXPECT_TRUE(co[x]) << cl.state_name(x) << " cannot reach ring 1";
  }
  EXPECT_EQ(initial, p.cell_count());
  // After every alarm the only command the closed loop allows is the turn.
  const int alarm = *cl.event("C");
  int alarms = 0;
  for (int x = 0; x < cl.states(); ++x)
    for (const auto& [e, y] : cl.out(x)) {
      if (e != alarm) continue;
      ++alarms;
      for (const auto& [e2, z] : cl.out(y)) {
        if (cl.event_info(e2).controllable) {
          EXPECT_EQ(cl.event_info(e2).name, "Ctheta+") << cl.state_name(y);
        }
      }
    }
  EXPECT_GT(alarms, 0);
}

INSTANTIATE_TEST_SUITE_P(Thesis, FormationSupervisors,
                         ::testing::Values(std::tuple{20.0, 5, 13}, std::tuple{50.0, 10, 20}));

TEST(FormationSupervisors, SphericalThesisConfiguration) {
  // Section 4.6.3 on n_r = 15, n_theta = 20, n_phi = 10 (3000 regions).
  const formation::SphericalPartition p(50, 15, 20, 10, CountConvention::Cells);
  const CellGraph cg = cell_graph(p);
  const Automaton g = formation_plant(cg), sf = reach_keep_supervisor(cg), sc = collision_supervisor(cg);
  EXPECT_TRUE(check_controllability(g, sf, region_coupling(g, sf, "S_F:")).controllable);
  EXPECT_TRUE(check_controllability(g, sc, region_coupling(g, sc, "S_C:")).controllable);
  const Automaton cl = formation_closed_loop(cg);
  EXPECT_TRUE(is_nonblocking(cl));
  const auto co = coaccessible_states(cl);
  int initial = 0;
  for (int x = 0; x < cl.states(); ++x)
    if (cl.initial(x)) {
      ++initial;
      EXPECT_TRUE(co[x]) << cl.state_name(x);
    }
  EXPECT_EQ(initial, 3000);
  // After every alarm the only command allowed is the turn.
  const int alarm = *cl.event("C");
  for (int x = 0; x < cl.states(); ++x)
    for (const auto& [e, y] : cl.out(x)) {
      if (e != alarm) continue;
      for (const auto& [e2, z] : cl.out(y)) {
        if (cl.event_info(e2).controllable) {
          ASSERT_EQ(cl.event_info(e2).name, "Ctheta+") << cl.state_name(y);
        }
      }
    }
  // SupCon from the declarative specifications gives the same closed loop in 3-D too.
  EXPECT_TRUE(language_equal(cl, formation_supcon(cg), true));
  // The thesis's scenario labels: R_{8,13,5} with the leader in R_{7,13,5} turns to R_{8,14,5}.
  int s = *cl.state("R(8,13,5)|S_F:R(8,13,5)|S_C:R(8,13,5)");
  s = *cl.next(s, *cl.event("C"));
  s = *cl.next(s, *cl.event("Ctheta+"));
  EXPECT_TRUE(cl.next(s, *cl.event("d(8,13,5>8,14,5)")).has_value());
  EXPECT_FALSE(cl.next(s, *cl.event("Cr-")).has_value());
}

TEST(FormationSupervisors, ASpecificationThatIgnoresTheAlarmIsRejectedAndRepaired) {
  // S_F without its alarm self-loops disables the uncontrollable event C.
  const PolarPartition p(20, 5, 13, CountConvention::Cells);
  const Automaton g = formation_plant(p), sf = reach_keep_supervisor(p);
  Automaton deaf;
  for (int e = 0; e < sf.events(); ++e) deaf.add_event(sf.event_info(e).name, sf.event_info(e).controllable);
  for (int x = 0; x < sf.states(); ++x) deaf.add_state(sf.state_name(x), sf.initial(x), sf.marked(x));
  for (int x = 0; x < sf.states(); ++x)
    for (const auto& [e, y] : sf.out(x))
      if (sf.event_info(e).name != "C") deaf.add_transition(x, e, y);
  const auto u = region_coupling(g, deaf, "S_F:");
  const ControllabilityVerdict v = check_controllability(g, deaf, u);
  EXPECT_FALSE(v.controllable);
  EXPECT_NE(v.violations.at(0).find("uncontrollable event \"C\""), std::string::npos);
  // SupCon keeps only what can be kept without disabling C: ring 1.
  const Automaton s = supcon(g, deaf, u);
  EXPECT_TRUE(is_nonblocking(s));
  std::vector<std::pair<int, int>> coupling;  // plant region -> the SupCon state built from it
  for (int y = 0; y < s.states(); ++y)
    if (s.initial(y)) coupling.emplace_back(*g.state(s.state_name(y).substr(0, s.state_name(y).find('|'))), y);
  EXPECT_EQ(coupling.size(), static_cast<std::size_t>(p.sectors()));
  EXPECT_TRUE(check_controllability(g, s, coupling).controllable);
  for (int x = 0; x < s.states(); ++x)
    EXPECT_TRUE(s.state_name(x).rfind("R(1,", 0) == 0 || s.state_name(x).rfind("keep(1,", 0) == 0) << s.state_name(x);
}

}  // namespace
}  // namespace hfc::des

namespace hfc::des {
namespace {

TEST(FormationSupervisors, SupConFromDeclarativeSpecificationsEqualsTheHandBuiltLoop) {
  for (const auto& [R, nr, nt] : {std::tuple{20.0, 5, 13}, std::tuple{50.0, 10, 20}}) {
    const CellGraph cg = cell_graph(PolarPartition(R, nr, nt, CountConvention::Cells));
    const Automaton hand = formation_closed_loop(cg);
    const Automaton synth = formation_supcon(cg);
    EXPECT_TRUE(language_equal(hand, synth, false)) << "generated languages differ";
    EXPECT_TRUE(language_equal(hand, synth, true)) << "marked languages differ";
    EXPECT_TRUE(is_nonblocking(synth));
    // The comparison has teeth: the open-loop plant generates strictly more.
    EXPECT_TRUE(language_included(hand, formation_plant(cg)));
    EXPECT_FALSE(language_included(formation_plant(cg), hand));
  }
}

}  // namespace
}  // namespace hfc::des
