// Google Benchmark: hfc's solvers side by side with SLICOT in the same run.
//   ARE:        solve_hamiltonian_are            vs SB02MD (Schur method, no scaling)
//   H-inf norm: hinf_norm (tol 1e-10)            vs AB13DD (tol 1e-10)
//   gamma*:     design_hinf_state_feedback       vs the same bisection with SB02MD inside
// Results and the command line: docs/benchmarks.md.
#include <benchmark/benchmark.h>

#include <chrono>

#include "analysis/hinf_norm.hpp"
#include "helion_fixture.hpp"
#include "oracle/slicot.hpp"
#include "random_systems.hpp"
#include "synthesis/hinf_state_feedback.hpp"
#include "synthesis/lapack.hpp"
#include "synthesis/riccati.hpp"

namespace hfc {

struct AreCase {
  Eigen::MatrixXd A, S, Q;
};

AreCase are_case(int n, unsigned seed = 0) {
  std::mt19937 rng(seed ? seed : 1000 + n);
  AreCase c;
  c.A = testing::random_matrix(rng, n, n) / std::sqrt(double(n));
  const Eigen::MatrixXd B = testing::random_matrix(rng, n, std::max(1, n / 3));
  c.S = B * B.transpose();
  const Eigen::MatrixXd C = testing::random_matrix(rng, n, n);
  c.Q = C.transpose() * C / n + Eigen::MatrixXd::Identity(n, n);
  return c;
}

void BM_Are_hfc(benchmark::State& st) {
  const AreCase c = are_case(static_cast<int>(st.range(0)));
  double res = 0;
  for (auto _ : st) {
    const AreSolution s = solve_hamiltonian_are(c.A, c.S, c.Q);
    res = s.relative_residual;
    benchmark::DoNotOptimize(s.P.data());
  }
  st.counters["residual"] = res;
}

void BM_Are_SB02MD(benchmark::State& st) {
  const AreCase c = are_case(static_cast<int>(st.range(0)));
  double res = 0;
  for (auto _ : st) {
    const Eigen::MatrixXd X = oracle::slicot_care(c.A, c.S, c.Q);
    benchmark::DoNotOptimize(X.data());
    res = are_relative_residual(c.A, c.S, c.Q, X);
  }
  st.counters["residual"] = res;
}

StateSpace norm_case(int n) {
  std::mt19937 rng(500 + n);
  return testing::random_stable_system(rng, n, 3, 2, false);
}

void BM_HinfNorm_hfc(benchmark::State& st) {
  const StateSpace s = norm_case(static_cast<int>(st.range(0)));
  double v = 0;
  for (auto _ : st) v = hinf_norm(s, 1e-10).value();
  st.counters["norm"] = v;
}

void BM_HinfNorm_AB13DD(benchmark::State& st) {
  const StateSpace s = norm_case(static_cast<int>(st.range(0)));
  double v = 0;
  for (auto _ : st) v = oracle::slicot_linf_norm(s.A, s.B, s.C, s.D, 1e-10).value;
  st.counters["norm"] = v;
}

// Two solvers over the same batch, alternating batch by batch inside one
// benchmark, each timed on its own: temporal noise on this shared machine then
// hits both alike, and the `ratio` counter (ours / SLICOT) is the robust figure.
template <class Ours, class Theirs>
void interleave(benchmark::State& st, std::size_t batch, const char* theirs_name, Ours&& ours, Theirs&& theirs) {
  double t_ours = 0, t_theirs = 0;
  using clock = std::chrono::steady_clock;
  for (auto _ : st) {
    const auto a = clock::now();
    ours();
    const auto b = clock::now();
    theirs();
    const auto c = clock::now();
    t_ours += std::chrono::duration<double, std::micro>(b - a).count();
    t_theirs += std::chrono::duration<double, std::micro>(c - b).count();
  }
  const double per = static_cast<double>(st.iterations()) * static_cast<double>(batch);
  st.counters["hfc_us"] = t_ours / per;
  st.counters[theirs_name] = t_theirs / per;
  st.counters["ratio"] = t_ours / t_theirs;
}

// 20 random systems per size (other seeds than the single-system case, with
// and without feedthrough), so that one system's iteration count does not
// decide the comparison.
void BM_HinfNorm_interleaved(benchmark::State& st) {
  const int n = static_cast<int>(st.range(0));
  std::vector<StateSpace> systems;
  for (int k = 0; k < 20; ++k) {
    std::mt19937 rng(9100 + 37 * n + k);
    systems.push_back(testing::random_stable_system(rng, n, 3, 2, k % 2 == 1));
  }
  interleave(
      st, systems.size(), "ab13dd_us", [&] { for (const auto& s : systems) benchmark::DoNotOptimize(hinf_norm(s, 1e-10).value()); },
      [&] { for (const auto& s : systems) benchmark::DoNotOptimize(oracle::slicot_linf_norm(s.A, s.B, s.C, s.D, 1e-10).value); });
}

// The ARE the same way: hfc (with its checks) and SB02MD on 20 random problems per size.
void BM_Are_interleaved(benchmark::State& st) {
  const int n = static_cast<int>(st.range(0));
  std::vector<AreCase> cases;
  for (int k = 0; k < 20; ++k) cases.push_back(are_case(n, 5000 + 100 * n + k));
  interleave(
      st, cases.size(), "sb02md_us", [&] { for (const auto& c : cases) benchmark::DoNotOptimize(solve_hamiltonian_are(c.A, c.S, c.Q).P.data()); },
      [&] { for (const auto& c : cases) benchmark::DoNotOptimize(oracle::slicot_care(c.A, c.S, c.Q).data()); });
}

// gamma* search plus the gain for both HeLion subsystems.
void BM_GammaStarHelion_hfc(benchmark::State& st) {
  const HinfProblem p1 = testing::helion_problem("subsystem_1"), p2 = testing::helion_problem("subsystem_2");
  GammaSearchOptions o;
  o.relative_tolerance = 1e-7;
  for (auto _ : st) {
    benchmark::DoNotOptimize(design_hinf_state_feedback(p1, o).F.data());
    benchmark::DoNotOptimize(design_hinf_state_feedback(p2, o).F.data());
  }
}

// The same bisection (same start, tolerance and feasibility rules: stabilising,
// P >= 0) with SB02MD as the Riccati solver.
double gamma_star_with_sb02md(const HinfProblem& p, double upper, double tol) {
  const Eigen::MatrixXd Rinv = (p.D.transpose() * p.D).inverse();
  const Eigen::MatrixXd Sb = p.B * Rinv * p.B.transpose(), EEt = p.E * p.E.transpose();
  const Eigen::MatrixXd Q = p.C.transpose() * p.C;  // D'C = 0 for the HeLion weights
  auto feasible = [&](double g) {
    try {
      const Eigen::MatrixXd X = oracle::slicot_care(p.A, Sb - EEt / (g * g), Q);
      const Eigen::MatrixXd F = -Rinv * p.B.transpose() * X;
      return X.allFinite() && Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd>(X).eigenvalues().minCoeff() >= -1e-9 &&
             is_hurwitz(p.A + p.B * F);
    } catch (const std::exception&) {
      return false;
    }
  };
  double lo = 0, hi = upper;
  while (hi - lo > tol * hi) {
    const double mid = lo > 0 ? std::sqrt(lo * hi) : 0.5 * hi;
    (feasible(mid) ? hi : lo) = mid;
  }
  return hi;
}

void BM_GammaStarHelion_SB02MD(benchmark::State& st) {
  const HinfProblem p1 = testing::helion_problem("subsystem_1"), p2 = testing::helion_problem("subsystem_2");
  double g1 = 0;
  for (auto _ : st) {
    g1 = gamma_star_with_sb02md(p1, 1e3, 1e-7);
    benchmark::DoNotOptimize(gamma_star_with_sb02md(p2, 1e3, 1e-7));
  }
  st.counters["gamma1_star"] = g1;
}

}  // namespace hfc

// hfc and its peer registered alternately for each size, so that both see the
// same machine state (this machine is shared; see docs/benchmarks.md).
int main(int argc, char** argv) {
  using namespace hfc;
  for (int n : {3, 8, 11, 16, 32, 64}) {
    benchmark::RegisterBenchmark("Are/hfc", BM_Are_hfc)->Arg(n)->Unit(benchmark::kMicrosecond);
    benchmark::RegisterBenchmark("Are/SB02MD", BM_Are_SB02MD)->Arg(n)->Unit(benchmark::kMicrosecond);
  }
  for (int n : {3, 8, 11, 16, 32, 64}) {
    benchmark::RegisterBenchmark("HinfNorm/hfc", BM_HinfNorm_hfc)->Arg(n)->Unit(benchmark::kMicrosecond);
    benchmark::RegisterBenchmark("HinfNorm/AB13DD", BM_HinfNorm_AB13DD)->Arg(n)->Unit(benchmark::kMicrosecond);
  }
  for (int n : {3, 8, 11, 16, 32, 64})
    benchmark::RegisterBenchmark("Are/interleaved20", BM_Are_interleaved)->Arg(n)->Unit(benchmark::kMillisecond);
  for (int n : {3, 8, 11, 16, 32, 64})
    benchmark::RegisterBenchmark("HinfNorm/interleaved20", BM_HinfNorm_interleaved)->Arg(n)->Unit(benchmark::kMillisecond);
  benchmark::RegisterBenchmark("GammaStarHelion/hfc", BM_GammaStarHelion_hfc)->Unit(benchmark::kMillisecond);
  benchmark::RegisterBenchmark("GammaStarHelion/SB02MD", BM_GammaStarHelion_SB02MD)->Unit(benchmark::kMillisecond);
  benchmark::Initialize(&argc, argv);
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
