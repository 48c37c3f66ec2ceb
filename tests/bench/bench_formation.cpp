// Google Benchmark: the full vertex-control table plus its validation, Ipopt and
// NLopt side by side (issue 3), also under an acceleration bound (issue 18); and a
// reconfiguration's slot assignment, branch and bound beside the exhaustive search. Results: docs/benchmarks.md.
#include <benchmark/benchmark.h>

#include "analysis/formation_validator.hpp"
#include "formation/exhaustive_assignment.hpp"
#include "synthesis/formation/formation_shape.hpp"
#include "synthesis/formation/reconfiguration.hpp"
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

// The slot assignment of a reconfiguration (synthesis/formation/reconfiguration.hpp):
// the branch and bound against the exhaustive search it reproduces, on a line
// abreast of n into a wedge (the search's worst shipped kind: many clear
// assignments of nearly equal length).
void BM_SlotAssignment(benchmark::State& st, int n, bool exhaustive) {
  const auto from = follower_offsets({ShapeKind::LineAbreast, n, 40, 0}), to = follower_offsets({ShapeKind::Wedge, n, 60, 0});
  for (auto _ : st) {
    if (exhaustive) benchmark::DoNotOptimize(exhaustive_assignment(from, to, 12).slot_of.data());
    else benchmark::DoNotOptimize(plan_reconfiguration(from, to, 5, 12).slot_of.data());
  }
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
  for (int n : {4, 6, 8, 10, 12, 15})
    for (bool exhaustive : {true, false}) {
      if (exhaustive && n > 8) continue;  // 10! = 3.6 million permutations: minutes
      benchmark::RegisterBenchmark(("SlotAssignment/" + std::to_string(n) + (exhaustive ? "/exhaustive" : "/branch_and_bound")).c_str(),
                                   [=](benchmark::State& st) { BM_SlotAssignment(st, n, exhaustive); })
          ->Unit(benchmark::kMillisecond);
    }
  benchmark::Initialize(&argc, argv);
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
