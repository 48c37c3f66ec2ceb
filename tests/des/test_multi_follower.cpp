// Local modular supervisors for N followers (synthesis/des/multi_follower.hpp):
// nonconflicting (verified compositionally, two orders, and against the direct
// product), equal in behaviour to the monolithic supervisor where that can be
// built (N = 2, 3), and safe: no reachable state puts two followers in cells
// closer than the separation, checked by dense sampling of the cells, a
// computation independent of the bound the specification was built from.
#include <gtest/gtest.h>

#include <cmath>
#include <algorithm>
#include <iostream>
#include <map>
#include <random>
#include <regex>
#include <set>

#include "analysis/des_verification.hpp"
#include "error_message.hpp"
#include "synthesis/des/forced_pair_supervisor.hpp"
#include "synthesis/des/multi_follower.hpp"
#include "synthesis/formation/cell_separation.hpp"
#include "synthesis/formation/formation_shape.hpp"

namespace hfc::des {
namespace {

using formation::CellIndex;
using formation::CountConvention;
using formation::FormationShape;
using formation::PolarPartition;
using formation::ShapeKind;

MultiFollowerProblem problem(ShapeKind kind, int n, double spacing, bool alarm) {
  MultiFollowerProblem p;
  p.partition = PolarPartition(10, 2, 4, CountConvention::Cells);
  p.offsets = formation::follower_offsets(FormationShape{kind, n, spacing, 0});
  p.separation_m = 3;
  p.position_uncertainty_m = 0.5;
  p.alarm_memory = alarm;
  return p;
}

Automaton product_of(const std::vector<Automaton>& c) {
  Automaton g = c[0];
  for (std::size_t k = 1; k < c.size(); ++k) g = parallel(g, c[k]);
  return g;
}

// The cells follower k may occupy in a composite state, read from its plant
// state's name ("fk:R(i,j)", "fk:d(i,j>k,l)", "fk:keep(1,j)") in the composite's name.
std::map<int, std::set<std::pair<int, int>>> occupied(const std::string& name, const PolarPartition& p) {
  static const std::regex plant_state(R"(f(\d+):(R\((\d+),(\d+)\)|d\((\d+),(\d+)>(\d+),(\d+)\)|keep\(1,(\d+)\)))");
  std::map<int, std::set<std::pair<int, int>>> occ;
  for (auto it = std::sregex_iterator(name.begin(), name.end(), plant_state); it != std::sregex_iterator(); ++it) {
    const auto& m = *it;
    const int k = std::stoi(m[1]);
    if (m[3].matched) occ[k].insert({std::stoi(m[3]), std::stoi(m[4])});
    if (m[5].matched) {
      occ[k].insert({std::stoi(m[5]), std::stoi(m[6])});
      occ[k].insert({std::stoi(m[7]), std::stoi(m[8])});
    }
    if (m[9].matched)
      for (int j = 1; j <= p.sectors(); ++j) occ[k].insert({1, j});
  }
  return occ;
}

// min |(y + o_k) - (z + o_l)| over dense samples of the two cells: at least the true separation.
double sampled_separation(const PolarPartition& p, CellIndex a, const Eigen::Vector2d& oa, CellIndex b,
                          const Eigen::Vector2d& ob) {
  double d = INFINITY;
  const int m = 40;
  for (int i = 0; i <= m; ++i)
    for (int k = 0; k <= m; ++k) {
      const double r = p.r(a.ring) + (p.r(a.ring + 1) - p.r(a.ring)) * i / m;
      const double t = p.theta(a.sector) + (p.theta(a.sector + 1) - p.theta(a.sector)) * k / m;
      d = std::min(d, formation::distance_to_cell_exact(p, b, Eigen::Vector2d(r * std::cos(t), r * std::sin(t)) + oa - ob));
    }
  return d;
}

// Every reachable state of g keeps every pair of followers apart; returns how many pair states were checked.
int expect_safe(const Automaton& g, const MultiFollowerProblem& p) {
  const double need = p.separation_m + 2 * p.position_uncertainty_m;
  std::map<std::tuple<int, int, int, int, int, int>, bool> memo;
  const auto reach = accessible_states(g);
  int checked = 0;
  for (int x = 0; x < g.states(); ++x) {
    if (!reach[x]) continue;
    const auto occ = occupied(g.state_name(x), p.partition);
    for (const auto& [k, ck] : occ)
      for (const auto& [l, cl] : occ) {
        if (l <= k) continue;
        for (const auto& a : ck)
          for (const auto& b : cl) {
            const auto key = std::tuple{k, l, a.first, a.second, b.first, b.second};
            auto it = memo.find(key);
            if (it == memo.end())
              it = memo.emplace(key, sampled_separation(p.partition, {a.first, a.second}, p.offsets[k - 1],
                                                        {b.first, b.second}, p.offsets[l - 1]) >= need).first;
            EXPECT_TRUE(it->second) << "followers " << k << ", " << l << " in R(" << a.first << "," << a.second
                                    << ") and R(" << b.first << "," << b.second << ") at state " << g.state_name(x);
            ++checked;
          }
      }
  }
  return checked;
}

// The product of the local supervisors, built directly: nonblocking (the check
// the compositional ones must agree with), equal to (or, `equal` false, included
// in) the monolithic supervisor's generated and marked languages, safe, and
// with some starts kept (every follower may start in some region).
void expect_joint_against_monolithic(const std::vector<Automaton>& comps, const MultiFollowerProblem& p, bool equal) {
  const Automaton joint = product_of(comps);
  EXPECT_TRUE(is_nonblocking(joint));
  const Automaton mono = monolithic_supervisor(p);
  for (const bool marked : {false, true})
    EXPECT_TRUE(equal ? language_equal(joint, mono, marked) : language_included(joint, mono, marked)) << "marked " << marked;
  EXPECT_GT(expect_safe(joint, p), 0);
  int starts = 0;
  for (const auto& [e, y] : joint.out(0)) starts += joint.event_info(e).name.find("start>") != std::string::npos;
  EXPECT_GT(starts, 0);
}

struct Case {
  ShapeKind kind;
  int followers;
  bool alarm;
};
class LocalModular : public ::testing::TestWithParam<Case> {};

TEST_P(LocalModular, NonconflictingSafeAndEqualToTheMonolithicSupervisor) {
  const Case c = GetParam();
  const MultiFollowerProblem p = problem(c.kind, c.followers, 14, c.alarm);
  const LocalModularSupervisors local = local_modular_supervisors(p);
  ASSERT_FALSE(local.pairs.empty());
  for (const auto& s : local.pairs) EXPECT_GT(s.unsafe_cell_pairs, 0) << "the separation constrains pair " << s.k << s.l;
  const auto comps = local.components();
  for (const auto order : {CompositionOrder::SmallestProductFirst, CompositionOrder::InOrder}) {
    const NonconflictVerdict v = verify_nonconflict(comps, 2'000'000, order);
    ASSERT_TRUE(v.proved) << v.reason;
    EXPECT_TRUE(v.nonconflicting) << v.reason;
  }
  expect_joint_against_monolithic(comps, p, true);
}

INSTANTIATE_TEST_SUITE_P(SmallFormations, LocalModular,
                         ::testing::Values(Case{ShapeKind::Column, 2, true}, Case{ShapeKind::Column, 3, false},
                                           Case{ShapeKind::Ring, 3, false}),
                         [](const auto& info) {
                           return formation::to_string(info.param.kind) + std::to_string(info.param.followers) +
                                  (info.param.alarm ? "_alarm" : "");
                         });

// The priority policy: nonconflict by the local certificate, confirmed by the
// exact verification; the product a safe sublanguage of the monolithic supervisor.
TEST_P(LocalModular, WithPriorityTheLocalCertificateProvesNonconflict) {
  const Case c = GetParam();
  MultiFollowerProblem p = problem(c.kind, c.followers, 14, c.alarm);
  p.policy = MultiFollowerProblem::Policy::Priority;
  const LocalModularSupervisors local = local_modular_supervisors(p);
  const NonconflictVerdict cert = priority_nonconflict(local, 1'000'000);
  ASSERT_TRUE(cert.proved) << cert.reason;
  EXPECT_TRUE(cert.nonconflicting);
  const NonconflictVerdict exact = verify_nonconflict(local.components(), 2'000'000);
  ASSERT_TRUE(exact.proved) << exact.reason;
  EXPECT_TRUE(exact.nonconflicting) << exact.reason;
  expect_joint_against_monolithic(local.components(), p, false);
}

TEST(LocalModular, TheCertificateRefusesPairSupervisorsThatRestrictTheFollowerWithWay) {
  // Symmetric pair supervisors restrict both followers: check (b) must fail, not pass.
  const LocalModularSupervisors sym = local_modular_supervisors(problem(ShapeKind::Column, 2, 14, true));
  const NonconflictVerdict v = priority_nonconflict(sym, 1'000'000);
  EXPECT_FALSE(v.proved);
  EXPECT_NE(v.reason.find("(b)"), std::string::npos) << v.reason;
}

// Follower 1 toggles between its start (unmarked) and marked with "a";
// S_12 lets follower 2 move ("b") only while 1 is unmarked. S_12 is trim
// and never disables "a", but once 1 is marked, 2 cannot finish alone.
LocalModularSupervisors toggling_family() {
  Automaton s1;
  const int a1 = s1.add_event("f1:a", true);
  const int u0 = s1.add_state("u0", true), u1 = s1.add_state("u1", false, true);
  s1.add_transition(u0, a1, u1);
  s1.add_transition(u1, a1, u0);
  Automaton s2;
  const int b2 = s2.add_event("f2:b", true);
  s2.add_transition(s2.add_state("v0", true), b2, s2.add_state("v1", false, true));
  Automaton pair;
  const int a = pair.add_event("f1:a", true), b = pair.add_event("f2:b", true);
  const int x0 = pair.add_state("x0", true), x1 = pair.add_state("x1"), x2 = pair.add_state("x2"),
            x3 = pair.add_state("x3", false, true);
  pair.add_transition(x0, a, x1);
  pair.add_transition(x1, a, x0);
  pair.add_transition(x0, b, x2);
  pair.add_transition(x2, a, x3);
  pair.add_transition(x3, a, x2);
  LocalModularSupervisors s;
  s.follower = {s1, s2};
  s.pairs.push_back({1, 2, pair, 0});
  return s;
}

TEST(LocalModular, TheCertificateRefusesAPairThatNeedsTheFollowerWithWayToMoveAgain) {
  // Check (c) fails. The exact verification finds the three nonconflicting
  // (1 may leave and come back): the certificate is sufficient, not necessary.
  const LocalModularSupervisors s = toggling_family();
  const NonconflictVerdict v = priority_nonconflict(s, 1000);
  EXPECT_FALSE(v.proved);
  EXPECT_NE(v.reason.find("(c) follower 2"), std::string::npos) << v.reason;
  const NonconflictVerdict exact = verify_nonconflict(s.components(), 1000);
  ASSERT_TRUE(exact.proved);
  EXPECT_TRUE(exact.nonconflicting);
}

TEST(LocalModular, EightFollowersInAColumnAreProvedNonconflictingAndTheStrategyWorksOnTheWholeProduct) {
  MultiFollowerProblem p;
  p.partition = PolarPartition(12, 3, 8, CountConvention::Cells);
  p.offsets = formation::follower_offsets(FormationShape{ShapeKind::Column, 8, 14, 0});
  p.separation_m = 3;
  p.position_uncertainty_m = 0.5;
  p.policy = MultiFollowerProblem::Policy::Priority;
  const LocalModularSupervisors local = local_modular_supervisors(p);
  EXPECT_EQ(local.pairs.size(), 7u);  // neighbours only: 28 m apart, the horizons (12 m) cannot meet
  const NonconflictVerdict cert = priority_nonconflict(local, 1'000'000);
  ASSERT_TRUE(cert.proved) << cert.reason;
  // The second computation: the strategy replayed on the whole product, on the fly.
  const StrategyReplay r = replay_priority_strategy(local, 20, 200, 3);
  EXPECT_TRUE(r.passed) << r.failure;
  EXPECT_EQ(r.walks, 20);
}

TEST(LocalModular, TheStrategyReplayFindsAStrandedFollower) {
  // A walk that marks follower 1 first finds follower 2 stranded.
  const LocalModularSupervisors s = toggling_family();
  const StrategyReplay r = replay_priority_strategy(s, 50, 3, 1);
  EXPECT_FALSE(r.passed);
  EXPECT_NE(r.failure.find("follower 2"), std::string::npos) << r.failure;
}

TEST(LocalModular, TheSafetySpecificationRemovesWhatTheSeparationForbids) {
  // Without any separation constraint (horizons far apart) there is no pair supervisor;
  // with one, the pair supervisor forbids some starts the followers' own supervisors allow.
  MultiFollowerProblem far = problem(ShapeKind::Column, 2, 40, true);
  EXPECT_TRUE(local_modular_supervisors(far).pairs.empty());
  EXPECT_EQ(local_modular_supervisors(far).apart.size(), 1u);
  const LocalModularSupervisors near = local_modular_supervisors(problem(ShapeKind::Column, 2, 14, true));
  ASSERT_EQ(near.pairs.size(), 1u);
  const Automaton own = parallel(near.follower[0], near.follower[1]);
  EXPECT_TRUE(language_included(near.pairs[0].supervisor, own));
  EXPECT_FALSE(language_included(own, near.pairs[0].supervisor));
}

// Whether the followers' own supervisors keep each pair apart from given
// starts (analysis/des_verification.hpp, own_supervisors_separate), over random
// shapes, spacings and starts: the two computations agree pair by pair; a pair
// called separated is safe in every reachable state of its two started
// supervisors by dense sampling (the names' cells, not the library's
// occupancy); a pair called not separated has its witness cells reachable.
TEST(OwnSupervisors, SeparationFromStartsAgreesTwiceAndWithSampling) {
  std::mt19937 rng(11);
  std::uniform_int_distribution<int> kind(0, 4), count(2, 3), ring(1, 2), sector(1, 4);
  std::uniform_real_distribution<double> spacing(12, 32);
  int separated = 0, not_separated = 0;
  for (int trial = 0; trial < 40; ++trial) {
    MultiFollowerProblem p = problem(static_cast<ShapeKind>(kind(rng)), count(rng), spacing(rng), trial % 2 == 0);
    p.policy = MultiFollowerProblem::Policy::Priority;
    LocalModularSupervisors s;
    try {
      s = local_modular_supervisors(p);
    } catch (const std::invalid_argument&) {
      continue;  // slots too close for any supervisor: nothing to judge
    }
    // Each follower's start set: one to three regions (where its estimate may place it).
    std::vector<std::vector<CellIndex>> starts(p.offsets.size());
    for (auto& set : starts)
      for (int n = 1 + trial % 3; n > 0; --n) {
        const CellIndex c{ring(rng), sector(rng)};
        if (std::find(set.begin(), set.end(), c) == set.end()) set.push_back(c);
      }
    const OwnSeparationVerdict a = own_supervisors_separate(p, s, starts, SeparationMethod::Product);
    const OwnSeparationVerdict b = own_supervisors_separate(p, s, starts, SeparationMethod::Independent);
    ASSERT_EQ(a.separated, b.separated) << trial;
    ASSERT_TRUE(a.refused_starts.empty()) << trial;  // every region reaches ring 1 under its own supervisor
    ASSERT_EQ(a.pairs.size(), s.pairs.size());
    for (std::size_t i = 0; i < a.pairs.size(); ++i) {
      const auto& pa = a.pairs[i];
      ASSERT_EQ(pa.separated, b.pairs[i].separated) << trial;
      const Automaton sk = started_in(s.follower[pa.k - 1], pa.k, starts[pa.k - 1]);
      const Automaton sl = started_in(s.follower[pa.l - 1], pa.l, starts[pa.l - 1]);
      if (pa.separated) {
        ++separated;
        EXPECT_GT(expect_safe(synchronous_product(sk, sl).g, p), 0) << trial;
      } else {
        ++not_separated;
        // "R(i,j) of follower k and R(m,n) of follower l": both cells occur in reachable states.
        std::smatch m;
        ASSERT_TRUE(std::regex_match(pa.witness, m, std::regex(R"(R\((\d+),(\d+)\) of follower \d+ and R\((\d+),(\d+)\) of follower \d+)"))) << pa.witness;
        auto reached = [&](const Automaton& g, int f, int r, int j) {
          const auto reach = accessible_states(g);
          for (int x = 0; x < g.states(); ++x)
            if (reach[x] && occupied(g.state_name(x), p.partition)[f].count({r, j})) return true;
          return false;
        };
        EXPECT_TRUE(reached(sk, pa.k, std::stoi(m[1]), std::stoi(m[2]))) << pa.witness;
        EXPECT_TRUE(reached(sl, pa.l, std::stoi(m[3]), std::stoi(m[4]))) << pa.witness;
      }
    }
  }
  EXPECT_GT(separated, 5);
  EXPECT_GT(not_separated, 5);
  // Sizes checked.
  const MultiFollowerProblem p = problem(ShapeKind::Column, 2, 30, true);
  const LocalModularSupervisors two = local_modular_supervisors(p);
  EXPECT_THROW(own_supervisors_separate(p, two, {{CellIndex{1, 1}}}, SeparationMethod::Product), std::invalid_argument);
  EXPECT_THROW(own_supervisors_separate(p, two, {{CellIndex{1, 1}}, {}}, SeparationMethod::Product), std::invalid_argument);
  // A larger start set reaches at least what a smaller one does: separated from {R(1,1), R(2,1)} implies from {R(1,1)}.
  const MultiFollowerProblem q = problem(ShapeKind::Column, 2, 16, true);
  const LocalModularSupervisors sq = local_modular_supervisors(q);
  const auto wide = own_supervisors_separate(q, sq, {{CellIndex{1, 1}, CellIndex{2, 1}}, {CellIndex{1, 1}}}, SeparationMethod::Product);
  const auto narrow = own_supervisors_separate(q, sq, {{CellIndex{1, 1}}, {CellIndex{1, 1}}}, SeparationMethod::Product);
  EXPECT_TRUE(!wide.separated || narrow.separated);
  ASSERT_FALSE(wide.pairs.empty());
  EXPECT_GE(wide.pairs[0].states, narrow.pairs[0].states);
}

// The unsafe cell pairs decided on demand (the out-of-step verdict's) equal
// the table Safe_kl is built from, cell pair by cell pair, for every pair of
// random shapes' followers.
TEST(OwnSupervisors, UnsafeCellPairsOnDemandEqualTheTable) {
  std::mt19937 rng(5);
  std::uniform_int_distribution<int> kind(0, 4);
  std::uniform_real_distribution<double> spacing(8, 30);
  for (int trial = 0; trial < 6; ++trial) {
    const MultiFollowerProblem p = problem(static_cast<ShapeKind>(kind(rng)), 3, spacing(rng), true);
    const int n = p.partition.cell_count();
    for (int k = 1; k <= 3; ++k)
      for (int l = 1; l <= 3; ++l) {
        if (k == l) continue;
        const std::vector<char> table = unsafe_cell_pairs(p, k, l);
        UnsafeCellPairsOnDemand lazy(p, p.offsets[static_cast<std::size_t>(k - 1)] - p.offsets[static_cast<std::size_t>(l - 1)]);
        for (int j = n - 1; j >= 0; --j)  // in another order than the table's, twice: what is remembered is what was decided
          for (int i = 0; i < n; ++i) ASSERT_EQ(lazy(i, j), table[static_cast<std::size_t>(i * n + j)] != 0) << trial << " " << k << l << " " << i << "," << j;
        for (int i = 0; i < n; ++i) ASSERT_EQ(lazy(i, 0), table[static_cast<std::size_t>(i * n)] != 0);
      }
  }
  const MultiFollowerProblem p = problem(ShapeKind::Column, 2, 20, true);
  EXPECT_THROW(UnsafeCellPairsOnDemand(p, Eigen::Vector2d(NAN, 0)), std::invalid_argument);
  UnsafeCellPairsOnDemand lazy(p, Eigen::Vector2d(20, 0));
  EXPECT_THROW(lazy(p.partition.cell_count(), 0), std::out_of_range);
  EXPECT_THROW(lazy(0, -1), std::out_of_range);
}

// Followers out of step (a reconfiguration flown on ring 1): every pair at
// every two different stages, Product and Independent agreeing combination by
// combination, and each equal to the in-step verdict of a problem that puts
// the two followers at those stages' slots (the own supervisors do not depend
// on the slots, so that problem is the combination, judged by the table-based
// code). Random shapes, stage shifts and start sets.
TEST(OwnSupervisors, OutOfStepVerdictsAgreeTwiceAndWithTheMixedProblem) {
  std::mt19937 rng(23);
  std::uniform_int_distribution<int> kind(0, 4), ring(1, 2), sector(1, 4);
  std::uniform_real_distribution<double> spacing(14, 30), shift(-6, 6);
  int judged = 0, unsafe = 0, apart = 0;
  for (int trial = 0; trial < 12; ++trial) {
    const MultiFollowerProblem base = problem(static_cast<ShapeKind>(kind(rng)), 3, spacing(rng), trial % 2 == 0);
    std::vector<MultiFollowerProblem> stages(3, base);
    std::vector<LocalModularSupervisors> own;
    std::vector<std::vector<std::vector<CellIndex>>> starts(3, std::vector<std::vector<CellIndex>>(3));
    for (std::size_t a = 0; a < 3; ++a) {
      for (auto& o : stages[a].offsets) o += Eigen::Vector2d(shift(rng), shift(rng)) * static_cast<double>(a);
      own.push_back(own_supervisors(stages[a]));
      for (auto& set : starts[a])
        for (int n = 1 + trial % 2; n > 0; --n) {
          const CellIndex c{ring(rng), sector(rng)};
          if (std::find(set.begin(), set.end(), c) == set.end()) set.push_back(c);
        }
    }
    const OutOfStepVerdict x = own_supervisors_separate_out_of_step(stages, own, starts, SeparationMethod::Product);
    const OutOfStepVerdict y = own_supervisors_separate_out_of_step(stages, own, starts, SeparationMethod::Independent);
    // On one thread and on three: the same verdict, combination by combination (each is judged alone).
    for (const int threads : {1, 3}) {
      const OutOfStepVerdict z = own_supervisors_separate_out_of_step(stages, own, starts, SeparationMethod::Product, threads);
      ASSERT_EQ(z.pairs.size(), x.pairs.size()) << threads;
      EXPECT_EQ(z.separated, x.separated);
      EXPECT_EQ(z.apart, x.apart);
      for (std::size_t i = 0; i < z.pairs.size(); ++i) {
        const auto &p = z.pairs[i], &q = x.pairs[i];
        EXPECT_EQ(std::tie(p.k, p.l, p.stage_k, p.stage_l, p.states, p.separated, p.witness),
                  std::tie(q.k, q.l, q.stage_k, q.stage_l, q.states, q.separated, q.witness))
            << trial << ", " << threads << " threads, combination " << i;
      }
    }
    ASSERT_TRUE(x.refused_starts.empty());
    ASSERT_EQ(x.pairs.size(), y.pairs.size());
    ASSERT_EQ(x.apart, y.apart);
    ASSERT_EQ(x.separated, y.separated);
    EXPECT_EQ(static_cast<int>(x.pairs.size()) + x.apart, 3 * 3 * 2);  // 3 pairs of followers x 6 ordered pairs of different stages
    std::size_t next = 0;
    for (int k = 1; k <= 3; ++k)
      for (int l = k + 1; l <= 3; ++l)
        for (int a = 0; a < 3; ++a)
          for (int b = 0; b < 3; ++b) {
            if (a == b) continue;
            MultiFollowerProblem mixed = stages[static_cast<std::size_t>(a)];
            mixed.offsets[static_cast<std::size_t>(l - 1)] = stages[static_cast<std::size_t>(b)].offsets[static_cast<std::size_t>(l - 1)];
            std::vector<std::vector<CellIndex>> mixed_starts = starts[static_cast<std::size_t>(a)];
            mixed_starts[static_cast<std::size_t>(l - 1)] = starts[static_cast<std::size_t>(b)][static_cast<std::size_t>(l - 1)];
            const LocalModularSupervisors ms = own_supervisors(mixed);
            const auto in_step = own_supervisors_separate(mixed, ms, mixed_starts, SeparationMethod::Product);
            const auto it = std::find_if(in_step.pairs.begin(), in_step.pairs.end(), [&](const auto& q) { return q.k == k && q.l == l; });
            if (it == in_step.pairs.end()) {
              ++apart;
              continue;  // apart in the mixed problem: not among the verdict's pairs
            }
            ASSERT_LT(next, x.pairs.size());
            const auto& q = x.pairs[next];
            EXPECT_EQ(std::tie(q.k, q.l, q.stage_k, q.stage_l), std::tie(k, l, a, b)) << trial;
            EXPECT_EQ(q.separated, it->separated) << trial << ": " << k << "@" << a << " " << l << "@" << b;
            EXPECT_EQ(q.states, it->states) << trial;
            EXPECT_EQ(y.pairs[next].separated, q.separated) << trial;
            ++judged, unsafe += !q.separated, ++next;
          }
    EXPECT_EQ(next, x.pairs.size()) << trial;
  }
  EXPECT_GT(judged, 20);
  EXPECT_GT(unsafe, 2);  // both verdicts occur
  EXPECT_GT(judged - unsafe, 2);
  EXPECT_GT(apart, 0);
  // Sizes and problems checked, the stage named.
  const MultiFollowerProblem p = problem(ShapeKind::Column, 2, 30, true);
  const LocalModularSupervisors s = own_supervisors(p);
  const std::vector<std::vector<CellIndex>> st = {{CellIndex{1, 1}}, {CellIndex{1, 1}}};
  EXPECT_THROW(own_supervisors_separate_out_of_step({}, {}, {}, SeparationMethod::Product), std::invalid_argument);
  EXPECT_THROW(own_supervisors_separate_out_of_step({p, p}, {s}, {st, st}, SeparationMethod::Product), std::invalid_argument);
  MultiFollowerProblem wider = p;
  wider.separation_m = 5;
  try {
    own_supervisors_separate_out_of_step({p, wider}, {s, s}, {st, st}, SeparationMethod::Product);
    ADD_FAILURE() << "a stage with another separation was judged";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("stages[1]"), std::string::npos) << e.what();
  }
  const std::vector<std::vector<CellIndex>> short_starts = {{CellIndex{1, 1}}};
  EXPECT_THROW(own_supervisors_separate_out_of_step({p, p}, {s, s}, {st, short_starts}, SeparationMethod::Product), std::invalid_argument);
}

// A budget too small for check (b)'s product leaves the verdict unproved with
// the check named; it once escaped as std::length_error (exit 3 from the command).
TEST(LocalModular, TheCertificateWithinATinyBudgetIsUnprovedNotAnError) {
  MultiFollowerProblem p = problem(ShapeKind::Column, 3, 14, true);
  p.policy = MultiFollowerProblem::Policy::Priority;
  const LocalModularSupervisors s = local_modular_supervisors(p);
  NonconflictVerdict v;
  ASSERT_NO_THROW(v = priority_nonconflict(s, 10));
  EXPECT_FALSE(v.proved);
  EXPECT_NE(v.reason.find("(b) followers 1 and 2: the product exceeds the budget of 10"), std::string::npos) << v.reason;
  EXPECT_TRUE(priority_nonconflict(s, 1'000'000).proved);
}

TEST(LocalModular, BadProblemsAreRefusedWithTheFieldNamed) {
  auto message = [](const MultiFollowerProblem& p) {
    return testing::invalid_argument_message([&] { local_modular_supervisors(p); });
  };
  MultiFollowerProblem p = problem(ShapeKind::Column, 2, 14, true);
  p.offsets.clear();
  EXPECT_NE(message(p).find("offsets"), std::string::npos);
  p = problem(ShapeKind::Column, 2, 14, true);
  p.offsets[1].x() = NAN;
  EXPECT_NE(message(p).find("offsets[1]"), std::string::npos);
  p = problem(ShapeKind::Column, 2, 14, true);
  p.separation_m = -1;
  EXPECT_NE(message(p).find("separation_m"), std::string::npos);
  p = problem(ShapeKind::Column, 2, 14, true);
  p.position_uncertainty_m = NAN;
  EXPECT_NE(message(p).find("position_uncertainty_m"), std::string::npos);
  // Slots 2 m apart cannot keep 3 m: ring 1 of both overlaps, so no state is marked and safe.
  EXPECT_NE(message(problem(ShapeKind::Column, 2, 2, true)).find("followers 1 and 2"), std::string::npos);
}

// The flyable pair supervisor (forced_pair_supervisor.hpp): follower l must
// command in every region and the starts are given. With one command per
// region (the thesis's alarm memory) it can decide nothing, so it is certified
// exactly when the own supervisors keep the pair apart; a free turn never
// certifies less; a policy of l's own state, where found, is replayed on the
// product with S_k and judged by dense sampling. Random shapes, spacings and
// start sets on two partitions.
TEST(ForcedPairSupervisor, WithOneCommandPerRegionItIsTheOwnSupervisorsVerdict) {
  std::mt19937 rng(29);
  std::uniform_int_distribution<int> kind(0, 4), count(1, 3);
  std::uniform_real_distribution<double> spacing(14, 44), separation(2, 6);
  int certified = 0, refused = 0, with_choice = 0, policies = 0;
  int only_with_free_turn = 0;
  for (int trial = 0; trial < 160; ++trial) {
    MultiFollowerProblem p = problem(static_cast<ShapeKind>(kind(rng)), 2, spacing(rng), true);
    if (trial % 2) p.partition = PolarPartition(12, 3, 8, CountConvention::Cells);
    p.separation_m = separation(rng);
    LocalModularSupervisors own;
    try {
      own = own_supervisors(p);
    } catch (const std::invalid_argument&) {
      continue;
    }
    if (own.pairs.empty()) continue;
    std::uniform_int_distribution<int> ring(1, p.partition.rings()), sector(1, p.partition.sectors());
    std::vector<std::vector<CellIndex>> starts(2);
    for (auto& set : starts)
      for (int n = count(rng); n > 0; --n) {
        const CellIndex c{ring(rng), sector(rng)};
        if (std::find(set.begin(), set.end(), c) == set.end()) set.push_back(c);
      }
    const bool apart = own_supervisors_separate(p, own, starts, SeparationMethod::Product).separated;
    const ForcedPairSupervisor on_alarm = forced_pair_supervisor(p, own.follower[0], 1, 2, starts[0], starts[1], TurnRule::OnAlarm);
    const ForcedPairSupervisor free = forced_pair_supervisor(p, own.follower[0], 1, 2, starts[0], starts[1], TurnRule::Free);
    ASSERT_EQ(on_alarm.certified, apart) << trial << ": " << on_alarm.witness;
    EXPECT_EQ(on_alarm.choice_states, 0u) << trial;
    if (on_alarm.certified) {
      ++certified;
      EXPECT_TRUE(free.certified) << trial;
      EXPECT_FALSE(on_alarm.own_state_policy.empty()) << trial;  // the thesis's own choice is one
    } else {
      ++refused;
      only_with_free_turn += free.certified;
      EXPECT_TRUE(std::regex_match(on_alarm.witness, std::regex(R"(R\(\d+,\d+\) of follower 1 with R\(\d+,\d+\) of follower 2|no start pair.*)")))
          << on_alarm.witness;
    }
    with_choice += free.choice_states > 0;
    if (free.own_state_policy.empty()) continue;
    ++policies;
    // Replay: l flies only the policy's command in each of its own states, against S_k from its starts.
    const Automaton& b = free.follower_own;
    Automaton flown;
    for (int e = 0; e < b.events(); ++e) flown.add_event(b.event_info(e).name, b.event_info(e).controllable);
    for (int x = 0; x < b.states(); ++x) flown.add_state(b.state_name(x), b.initial(x), b.marked(x));
    for (int x = 0; x < b.states(); ++x)
      for (const auto& [e, y] : b.out(x))
        if (!b.event_info(e).controllable || free.own_state_policy[static_cast<std::size_t>(x)] == e) flown.add_transition(x, e, y);
    EXPECT_GT(expect_safe(synchronous_product(started_in(own.follower[0], 1, starts[0]), flown).g, p), 0) << trial;
  }
  std::cout << certified << " certified, " << refused << " refused, " << with_choice << " with a choice, " << policies
            << " own-state policies; certified only with the free turn: " << only_with_free_turn << "\n";
  EXPECT_GT(certified, 5);
  EXPECT_GT(refused, 5);
  EXPECT_GT(with_choice, 5);
  EXPECT_GE(policies, certified);
}

// SupCon's priority pair supervisor keeps some start pairs the flyable one
// cannot: it does so by disabling follower l's command in a region (the
// "wait" the flight does not have), found here in a reachable state.
TEST(ForcedPairSupervisor, SupConsPairSupervisorKeepsPairsApartOnlyByWaiting) {
  MultiFollowerProblem p = problem(ShapeKind::Column, 2, 14, true);
  p.policy = MultiFollowerProblem::Policy::Priority;
  const LocalModularSupervisors s = local_modular_supervisors(p);
  ASSERT_EQ(s.pairs.size(), 1u);
  const Automaton& s12 = s.pairs[0].supervisor;
  int supcon_only = 0, waits = 0;
  for (int i = 1; i <= p.partition.rings(); ++i)
    for (int j = 1; j <= p.partition.sectors(); ++j)
      for (int m = 1; m <= p.partition.rings(); ++m)
        for (int n = 1; n <= p.partition.sectors(); ++n) {
          const std::vector<CellIndex> sk{{i, j}}, sl{{m, n}};
          const bool forced = forced_pair_supervisor(p, s.follower[0], 1, 2, sk, sl, TurnRule::OnAlarm).certified;
          // SupCon's verdict for this start pair: both start events enabled in turn.
          int x = 0;
          while (!s12.initial(x)) ++x;
          const auto a = s12.event("f1:start>" + region_name(CellIndex{i, j}));
          const auto y = a ? s12.next(x, *a) : std::nullopt;
          const auto b = s12.event("f2:start>" + region_name(CellIndex{m, n}));
          const bool supcon = y && b && s12.next(*y, *b);
          EXPECT_FALSE(forced && !supcon) << region_name(CellIndex{i, j}) << " " << region_name(CellIndex{m, n});
          supcon_only += supcon && !forced;
        }
  EXPECT_GT(supcon_only, 0);
  const auto reach = accessible_states(s12);
  for (int x = 0; x < s12.states(); ++x) {
    const std::string& name = s12.state_name(x);
    if (!reach[x] || name.find("|f2:R(") == std::string::npos) continue;
    bool commands = false;
    for (const auto& [e, y] : s12.out(x)) commands = commands || (s12.event_info(e).controllable && s12.event_info(e).name.rfind("f2:", 0) == 0);
    waits += !commands;
  }
  EXPECT_GT(waits, 0);
}

TEST(ForcedPairSupervisor, RefusesBadArgumentsNamingThem) {
  const MultiFollowerProblem p = problem(ShapeKind::Column, 2, 20, true);
  const LocalModularSupervisors own = own_supervisors(p);
  const std::vector<CellIndex> one{{1, 1}};
  EXPECT_NE(testing::invalid_argument_message([&] { forced_pair_supervisor(p, own.follower[0], 2, 1, one, one, TurnRule::OnAlarm); }).find("k < l"), std::string::npos);
  EXPECT_NE(testing::invalid_argument_message([&] { forced_pair_supervisor(p, own.follower[0], 1, 3, one, one, TurnRule::OnAlarm); }).find("of 2"), std::string::npos);
  EXPECT_NE(testing::invalid_argument_message([&] { forced_pair_supervisor(p, own.follower[0], 1, 2, {}, one, TurnRule::OnAlarm); }).find("starts of follower 1"), std::string::npos);
  EXPECT_NE(testing::invalid_argument_message([&] { forced_pair_supervisor(p, own.follower[0], 1, 2, one, {{3, 1}}, TurnRule::OnAlarm); }).find("R(3,1) is outside"), std::string::npos);
  EXPECT_NE(testing::invalid_argument_message([&] { forced_pair_supervisor(p, own.follower[1], 1, 2, one, one, TurnRule::OnAlarm); }).find("not follower 1's"), std::string::npos);
}

}  // namespace
}  // namespace hfc::des
