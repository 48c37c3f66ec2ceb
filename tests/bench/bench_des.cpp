// Google Benchmark (issue 4): for the 3-D configuration (15 x 20 x 10), build
// the plant G, S_F and S_C, compose G || S_F || S_C, verify controllability and
// nonblocking, and SupCon(G, S_F). Results: docs/benchmarks.md.
#include <benchmark/benchmark.h>

#include <sys/resource.h>

#include <algorithm>
#include <cmath>

#include "analysis/des_verification.hpp"
#include "des/textbook_supcon.hpp"
#include "synthesis/des/forced_pair_supervisor.hpp"
#include "synthesis/des/formation_supervisors.hpp"
#include "synthesis/des/multi_follower.hpp"
#include "synthesis/formation/formation_shape.hpp"

namespace hfc::des {

void BM_Supervisors3D(benchmark::State& st) {
  const int nr = static_cast<int>(st.range(0));
  const formation::SphericalPartition p(50, nr, 20, 10, formation::CountConvention::Cells);
  std::size_t states = 0, transitions = 0;
  for (auto _ : st) {
    const CellGraph cg = cell_graph(p);
    const Automaton g = formation_plant(cg), sf = reach_keep_supervisor(cg), sc = collision_supervisor(cg);
    const auto uf = region_coupling(g, sf, "S_F:"), uc = region_coupling(g, sc, "S_C:");
    const bool ok = check_controllability(g, sf, uf).controllable && check_controllability(g, sc, uc).controllable;
    const Automaton cl = formation_closed_loop(cg);
    const bool nb = is_nonblocking(cl);
    const Automaton sup = supcon(g, sf, uf);
    benchmark::DoNotOptimize(ok && nb && sup.states() > 0);
    states = g.states() + cl.states();
    transitions = g.transitions() + cl.transitions();
  }
  st.counters["plant_states"] = formation_plant(cell_graph(p)).states();
  st.counters["states_per_s"] = benchmark::Counter(static_cast<double>(states), benchmark::Counter::kIsIterationInvariantRate);
  st.counters["transitions_per_s"] =
      benchmark::Counter(static_cast<double>(transitions), benchmark::Counter::kIsIterationInvariantRate);
}
BENCHMARK(BM_Supervisors3D)->Arg(15)->Arg(60)->Arg(240)->Unit(benchmark::kMillisecond);

// The symmetric pair supervisor of the four-follower wedge's followers 1 and 3
// (the Section 4.5 partition, 20 m, 5 x 13, slots 40 m apart, 3 m separation,
// 5.29 m uncertainty: data/formation/wedge_4_flight.json), SupCon(G_1 || G_3,
// K_1 || K_3 || Safe_13), by the library's worklist (arg 0) and by the textbook
// iteration it replaced (arg 1), on the same automata.
MultiFollowerProblem wedge_problem() {
  MultiFollowerProblem p;
  p.partition = formation::PolarPartition(20, 5, 13, formation::CountConvention::Cells);
  p.offsets = formation::follower_offsets(formation::FormationShape{formation::ShapeKind::Wedge, 4, 40, 0});
  p.separation_m = 3;
  p.position_uncertainty_m = 5.29;
  return p;
}

void BM_SupConWedgePair(benchmark::State& st) {
  const MultiFollowerProblem p = wedge_problem();
  const CellGraph g = cell_graph(p.partition);
  const Automaton plant = parallel(follower_plant(g, "f1:"), follower_plant(g, "f3:"));
  const Automaton spec = parallel(pair_safety_specification(p, 1, 3),
                                  parallel(follower_specification(g, "f1:", true), follower_specification(g, "f3:", true)));
  std::size_t states = 0;
  for (auto _ : st) {
    const Automaton s = st.range(0) == 0 ? supcon(plant, spec) : testing::textbook_supcon(plant, spec);
    states = static_cast<std::size_t>(s.states());
    benchmark::DoNotOptimize(states);
  }
  st.counters["plant_states"] = plant.states();
  st.counters["spec_states"] = spec.states();
  st.counters["supervisor_states"] = static_cast<double>(states);
}
BENCHMARK(BM_SupConWedgePair)->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond)->Iterations(1);

// The wedge's pair 1-3 flown (data/formation/wedge_4_flight.json): each
// follower's start set the 39 cells within 6 m of its start 4.5 m from its
// slot towards the leader. The own supervisors' separation by the reachable
// product (arg 0, the verdict the flyable pair supervisor confirms) beside the
// flyable pair supervisor with the thesis's turn rule (1) and with a free turn
// (2, with the search for a policy of follower 3's own state).
void BM_FlyablePairSupervisor(benchmark::State& st) {
  const MultiFollowerProblem p = wedge_problem();
  const LocalModularSupervisors own = own_supervisors(p);
  std::vector<std::vector<formation::CellIndex>> starts(p.offsets.size());
  for (std::size_t k = 0; k < p.offsets.size(); ++k) {
    const Eigen::Vector2d rel = -4.5 * p.offsets[k].normalized();
    for (int c = 0; c < p.partition.cell_count(); ++c) {
      const formation::CellIndex cell{c / p.partition.sectors() + 1, c % p.partition.sectors() + 1};
      if (p.partition.distance_to_cell(cell, rel) <= 6) starts[k].push_back(cell);
    }
  }
  bool apart = false;
  for (auto _ : st) {
    if (st.range(0) == 0) {
      LocalModularSupervisors one = own;
      one.pairs.erase(std::remove_if(one.pairs.begin(), one.pairs.end(), [](const PairSupervisor& q) { return !(q.k == 1 && q.l == 3); }), one.pairs.end());
      apart = own_supervisors_separate(p, one, starts, SeparationMethod::Product).separated;
    } else {
      apart = forced_pair_supervisor(p, own.follower[0], 1, 3, starts[0], starts[2], st.range(0) == 1 ? TurnRule::OnAlarm : TurnRule::Free).certified;
    }
    benchmark::DoNotOptimize(apart);
  }
  st.counters["start_cells"] = static_cast<double>(starts[0].size());
  st.counters["apart"] = apart;
}
BENCHMARK(BM_FlyablePairSupervisor)->Arg(0)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond);

// The out-of-step verdict's geometry (a reconfiguration flown on ring 1): for
// one combination of the wedge (followers 1 and 3, 40 m apart, the Section 4.5
// partition, 5.29 m uncertainty), the unsafe cell pairs as the in-step verdict
// decides them, the whole 65 x 65 table (arg 0), against on demand for the
// cells the two started supervisors reach (arg 1), as the out-of-step verdict
// does for each of its combinations.
void BM_OutOfStepUnsafeCells(benchmark::State& st) {
  const MultiFollowerProblem p = wedge_problem();
  const LocalModularSupervisors own = own_supervisors(p);
  // Started anywhere within 8 m of the slot (a step's start set), what each of the two may reach.
  auto reached = [&](int k) {
    std::vector<formation::CellIndex> starts;
    for (int c = 0; c < p.partition.cell_count(); ++c) {
      const formation::CellIndex cell{c / p.partition.sectors() + 1, c % p.partition.sectors() + 1};
      if (p.partition.distance_to_cell(cell, Eigen::Vector2d::Zero()) <= 8) starts.push_back(cell);
    }
    std::vector<char> seen(static_cast<std::size_t>(p.partition.cell_count()), 0);
    for (const auto& occ : follower_occupancy(p, started_in(own.follower[static_cast<std::size_t>(k - 1)], k, starts), k))
      for (int c : occ) seen[static_cast<std::size_t>(c)] = 1;
    std::vector<int> cells;
    for (int c = 0; c < p.partition.cell_count(); ++c)
      if (seen[static_cast<std::size_t>(c)]) cells.push_back(c);
    return cells;
  };
  const std::vector<int> a = reached(1), b = reached(3);
  const Eigen::Vector2d shift = p.offsets[0] - p.offsets[2];
  long unsafe = 0;
  for (auto _ : st) {
    unsafe = 0;
    if (st.range(0) == 0) {
      const std::vector<char> table = unsafe_cell_pairs(p, 1, 3);
      const std::size_t n = static_cast<std::size_t>(p.partition.cell_count());
      for (int i : a)
        for (int j : b) unsafe += table[static_cast<std::size_t>(i) * n + static_cast<std::size_t>(j)];
    } else {
      UnsafeCellPairsOnDemand on_demand(p, shift);
      for (int i : a)
        for (int j : b) unsafe += on_demand(i, j);
    }
    benchmark::DoNotOptimize(unsafe);
  }
  st.counters["reached_cells"] = static_cast<double>(a.size() + b.size());
  st.counters["unsafe_reached_pairs"] = static_cast<double>(unsafe);
}
BENCHMARK(BM_OutOfStepUnsafeCells)->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond);

// The out-of-step verdict by Product on 1 thread (arg 1) against 2 (arg 2),
// the same run: the wedge opening in 4 stages (f1 and f3 stepping 5 m east per
// stage, f2 and f4 5 m west; stage 0 the wedge), each follower started within
// 8 m of its slot. Every pair at every two different stages.
void BM_OutOfStepVerdictThreads(benchmark::State& st) {
  std::vector<MultiFollowerProblem> stages(4, wedge_problem());
  std::vector<LocalModularSupervisors> own;
  std::vector<formation::CellIndex> near;
  for (int c = 0; c < stages[0].partition.cell_count(); ++c) {
    const formation::CellIndex cell{c / stages[0].partition.sectors() + 1, c % stages[0].partition.sectors() + 1};
    if (stages[0].partition.distance_to_cell(cell, Eigen::Vector2d::Zero()) <= 8) near.push_back(cell);
  }
  std::vector<std::vector<std::vector<formation::CellIndex>>> starts(4, std::vector<std::vector<formation::CellIndex>>(4, near));
  for (std::size_t s = 0; s < stages.size(); ++s) {
    for (std::size_t k = 0; k < 4; ++k) stages[s].offsets[k].y() += (k % 2 == 0 ? 5.0 : -5.0) * static_cast<double>(s);
    own.push_back(own_supervisors(stages[s]));
  }
  const int threads = static_cast<int>(st.range(0));
  OutOfStepVerdict v;
  for (auto _ : st) {
    v = own_supervisors_separate_out_of_step(stages, own, starts, SeparationMethod::Product, threads);
    benchmark::DoNotOptimize(v.separated);
  }
  std::size_t states = 0;
  for (const auto& q : v.pairs) states += q.states;
  st.counters["combinations"] = static_cast<double>(v.pairs.size());
  st.counters["product_states"] = static_cast<double>(states);
  st.counters["separated"] = v.separated;
}
BENCHMARK(BM_OutOfStepVerdictThreads)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond)->UseRealTime();

// Issue 18: N followers in a column (a chain of interacting pairs) on a
// 12 m, 3 x 8 partition, 14 m apart, 3 m separation, 0.5 m uncertainty.
// Synthesis: the local modular supervisors (one per follower, one per
// interacting pair), symmetric (0) or with priority (1). Verification: the
// priority certificate (local checks), and for the symmetric supervisors the
// exact compositional check within 250 000 states per composite (at N = 3 it
// had not finished after 10 min and 2.4 GB with 1 000 000). The
// monolithic product is never built; its size is stated as the product of the
// followers' plant sizes (an upper bound of the reachable plant product).
MultiFollowerProblem column_problem(int n, bool priority) {
  MultiFollowerProblem p;
  p.partition = formation::PolarPartition(12, 3, 8, formation::CountConvention::Cells);
  p.offsets = formation::follower_offsets({formation::ShapeKind::Column, n, 14, 0});
  p.separation_m = 3;
  p.position_uncertainty_m = 0.5;
  p.policy = priority ? MultiFollowerProblem::Policy::Priority : MultiFollowerProblem::Policy::Symmetric;
  return p;
}

double peak_rss_mb() {
  rusage ru{};
  getrusage(RUSAGE_SELF, &ru);
  return static_cast<double>(ru.ru_maxrss) / 1024.0;
}

void BM_LocalModularSynthesis(benchmark::State& st) {
  const MultiFollowerProblem p = column_problem(static_cast<int>(st.range(1)), st.range(0) == 1);
  std::size_t local_states = 0;
  for (auto _ : st) {
    const LocalModularSupervisors s = local_modular_supervisors(p);
    local_states = 0;
    for (const auto& c : s.components()) local_states += c.states();
  }
  st.counters["local_states"] = static_cast<double>(local_states);
  st.counters["start_pairs_kept_12"] = accepted_start_pairs(local_modular_supervisors(column_problem(2, st.range(0) == 1)).pairs[0]);
  st.counters["log10_monolithic_plant"] =
      static_cast<double>(st.range(1)) * std::log10(follower_plant(cell_graph(p.partition), "f1:").states());
  st.counters["peak_rss_MB"] = peak_rss_mb();
}
BENCHMARK(BM_LocalModularSynthesis)
    ->ArgsProduct({{0, 1}, {2, 4, 8, 16}})
    ->Unit(benchmark::kMillisecond)
    ->Iterations(1);

void BM_PriorityCertificate(benchmark::State& st) {
  const LocalModularSupervisors s = local_modular_supervisors(column_problem(static_cast<int>(st.range(0)), true));
  NonconflictVerdict v;
  for (auto _ : st) v = priority_nonconflict(s, 1'000'000);
  st.counters["proved"] = v.proved;
  st.counters["largest_local_product"] = static_cast<double>(v.largest_states);
  st.counters["peak_rss_MB"] = peak_rss_mb();
}
BENCHMARK(BM_PriorityCertificate)->Arg(2)->Arg(4)->Arg(8)->Arg(16)->Unit(benchmark::kMillisecond)->Iterations(1);

void BM_ExactNonconflict(benchmark::State& st) {
  const auto comps = local_modular_supervisors(column_problem(static_cast<int>(st.range(0)), false)).components();
  NonconflictVerdict v;
  for (auto _ : st) v = verify_nonconflict(comps, 250'000, CompositionOrder::SmallestProductFirst);
  st.counters["proved"] = v.proved;
  st.counters["nonconflicting"] = v.nonconflicting;
  st.counters["largest_composite"] = static_cast<double>(v.largest_states);
  st.counters["abstractions"] = v.abstractions;
  st.counters["peak_rss_MB"] = peak_rss_mb();
}
BENCHMARK(BM_ExactNonconflict)->Arg(2)->Arg(3)->Unit(benchmark::kMillisecond)->Iterations(1);

}  // namespace hfc::des

BENCHMARK_MAIN();
