// Google Benchmark (issue 4): for the 3-D configuration (15 x 20 x 10), build
// the plant G, S_F and S_C, compose G || S_F || S_C, verify controllability and
// nonblocking, and SupCon(G, S_F). Results: docs/benchmarks.md.
#include <benchmark/benchmark.h>

#include "analysis/des_verification.hpp"
#include "synthesis/des/formation_supervisors.hpp"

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

}  // namespace hfc::des

BENCHMARK_MAIN();
