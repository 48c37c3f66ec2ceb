// Google Benchmark: the full vertex-control table plus its validation, Ipopt and
// NLopt side by side (issue 3), also under an acceleration bound (issue 18). Results: docs/benchmarks.md.
#include <benchmark/benchmark.h>

#include "analysis/formation_validator.hpp"
#include "synthesis/formation/vertex_optimiser.hpp"

namespace hfc::formation {

// a_max_m_s2 > 0: the table designed to that in-cell command rate (the coupled cell problems).
void BM_Table2D(benchmark::State& st, double R_m, int n_r, int n_theta, Solver solver, double a_max_m_s2 = 0) {
  const PolarPartition p(R_m, n_r, n_theta, CountConvention::Cells);
  const VelocityBound U{VelocityBound::Kind::Ball, 1.0};
  VertexOptions o;
  o.solver = solver;
  o.acceleration_max_m_s2 = a_max_m_s2;
  double worst = 0;
  for (auto _ : st) {
    const VertexTable t = optimise_vertex_table(p, U, o);
    const auto verdicts = validate_vertex_table(t);
    worst = 1e9;
    for (const auto& v : verdicts)
      if (v.holds) worst = std::min(worst, v.margin);
    benchmark::DoNotOptimize(verdicts.data());
  }
  st.counters["min_margin"] = worst;
}

void BM_Table3D(benchmark::State& st, Solver solver) {
  const SphericalPartition p(50, 15, 20, 10, CountConvention::Cells);
  const VelocityBound U{VelocityBound::Kind::Ball, 1.0};
  VertexOptions o;
  o.solver = solver;
  double worst = 0;
  for (auto _ : st) {
    const VertexTable3 t = optimise_vertex_table_3d(p, U, o);  // includes the exact validation of every entry
    worst = 1e9;
    for (const auto& e : t.entries)
      if (e.feasible) worst = std::min(worst, e.margin);
    benchmark::DoNotOptimize(t.entries.data());
  }
  st.counters["min_margin"] = worst;
}

}  // namespace hfc::formation

int main(int argc, char** argv) {
  using namespace hfc::formation;
  for (auto [R, nr, nt] : {std::tuple{20.0, 5, 13}, std::tuple{50.0, 10, 20}})
    for (Solver s : {Solver::Ipopt, Solver::NLopt}) {
      const std::string name = "Table2D/R" + std::to_string(int(R)) + "_" + std::to_string(nr) + "x" +
                               std::to_string(nt) + "/" + to_string(s);
      benchmark::RegisterBenchmark(name.c_str(), [=](benchmark::State& st) { BM_Table2D(st, R, nr, nt, s); })
          ->Unit(benchmark::kMillisecond);
    }
  for (Solver s : {Solver::Ipopt, Solver::NLopt})
    benchmark::RegisterBenchmark(("Table2D/R50_10x20/a_max_0.2/" + to_string(s)).c_str(),
                                 [=](benchmark::State& st) { BM_Table2D(st, 50, 10, 20, s, 0.2); })
        ->Unit(benchmark::kMillisecond);
  for (Solver s : {Solver::Ipopt, Solver::NLopt})
    benchmark::RegisterBenchmark(("Table3D/R50_15x20x10/" + to_string(s)).c_str(),
                                 [=](benchmark::State& st) { BM_Table3D(st, s); })
        ->Unit(benchmark::kMillisecond);
  benchmark::Initialize(&argc, argv);
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
