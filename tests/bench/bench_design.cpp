// Google Benchmark: hfc's solvers side by side with SLICOT in the same run.
//   ARE:        solve_hamiltonian_are            vs SB02MD (Schur method, no scaling)
//   H-inf norm: hinf_norm (tol 1e-10)            vs AB13DD (tol 1e-10)
//   gamma*:     design_hinf_state_feedback       vs the same bisection with SB02MD inside
//   main job:   run_design on the HeLion spec, and the share of it taken by
//               the k-set certificates and the stability margins
// Results and the command line: docs/benchmarks.md.
#include <benchmark/benchmark.h>

#include <chrono>

#include "analysis/characteristic_loci.hpp"
#include "analysis/gain_certificate.hpp"
#include "analysis/hinf_norm.hpp"
#include "analysis/loops.hpp"
#include "analysis/stability_margins.hpp"
#include "design/margin_report.hpp"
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

void BM_Are_SB02MD_scaled(benchmark::State& st) {
  const AreCase c = are_case(static_cast<int>(st.range(0)));
  double res = 0;
  for (auto _ : st) {
    const oracle::SlicotCare x = oracle::slicot_care_scaled(c.A, c.S, c.Q, 'G');
    benchmark::DoNotOptimize(x.X.data());
    res = are_relative_residual(c.A, c.S, c.Q, x.X);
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

// The same against SB02MD with its general scaling (SCAL = 'G').
void BM_Are_interleaved_scaled(benchmark::State& st) {
  const int n = static_cast<int>(st.range(0));
  std::vector<AreCase> cases;
  for (int k = 0; k < 20; ++k) cases.push_back(are_case(n, 5000 + 100 * n + k));
  interleave(
      st, cases.size(), "sb02md_scaled_us",
      [&] { for (const auto& c : cases) benchmark::DoNotOptimize(solve_hamiltonian_are(c.A, c.S, c.Q).P.data()); },
      [&] { for (const auto& c : cases) benchmark::DoNotOptimize(oracle::slicot_care_scaled(c.A, c.S, c.Q, 'G').X.data()); });
}

// The main job (hfc-design on the HeLion spec, in process, no file output),
// and the two pieces issue 12 added to it, timed alone on the same loops.
void BM_MainJob(benchmark::State& st) {
  const DesignSpec& spec = testing::helion_spec();
  const PlantModel& model = testing::helion_model();
  for (auto _ : st) benchmark::DoNotOptimize(run_design(spec, model).subsystems.size());
}

struct MainJobLoops {
  std::vector<StateSpace> g_in, input, output;
  std::vector<double> k_max;
  std::vector<Eigen::MatrixXd> inner;              // A + B F
  std::vector<std::vector<Eigen::VectorXd>> k_p;  // K_p and its probes
};
const MainJobLoops& main_job_loops() {
  static const MainJobLoops l = [] {
    MainJobLoops m;
    const MarginReport r = run_design(testing::helion_spec(), testing::helion_model());
    for (std::size_t k = 0; k < r.subsystems.size(); ++k) {
      const SubsystemReport& s = r.subsystems[k];
      const PlantSubsystem& p = testing::helion_model().subsystem(s.key);
      const Eigen::VectorXd K_p = testing::helion_spec().subsystems[k].K_p;
      const StateSpace g = append_integrator(closed_inner_loop(p.A, p.B, p.C, s.hinf.F, s.G));
      m.g_in.push_back(g);
      m.k_max.push_back(testing::helion_spec().subsystems[k].k_max);
      m.input.push_back(plant_input_loop(p.A, p.B, p.C, s.hinf.F, s.G, K_p));
      m.output.push_back(outer_output_loop(g, K_p));
      m.inner.push_back(p.A + p.B * s.hinf.F);
      std::vector<Eigen::VectorXd> kp{K_p};
      for (const auto& probe : testing::helion_spec().subsystems[k].K_p_probes) kp.push_back(probe);
      m.k_p.push_back(kp);
    }
    return m;
  }();
  return l;
}

// The second computations: the k-set certificate, the Nyquist count of every
// K_p verdict, the Lyapunov check of A + B F.
void BM_MainJob_certificates(benchmark::State& st) {
  const MainJobLoops& l = main_job_loops();
  for (auto _ : st)
    for (std::size_t k = 0; k < l.g_in.size(); ++k) {
      benchmark::DoNotOptimize(eigenvalue_gain_certificate(l.g_in[k], l.k_max[k]).pieces.size());
      for (const Eigen::VectorXd& kp : l.k_p[k])
        benchmark::DoNotOptimize(nyquist_closed_loop_rhp(l.g_in[k], kp.asDiagonal().toDenseMatrix()));
      benchmark::DoNotOptimize(certify_hurwitz(l.inner[k]).by_lyapunov);
    }
}

void BM_MainJob_margins(benchmark::State& st) {
  const MainJobLoops& l = main_job_loops();
  for (auto _ : st)
    for (std::size_t k = 0; k < l.g_in.size(); ++k) {
      const std::vector<std::string> a{"1", "2"};
      benchmark::DoNotOptimize(loop_margins(l.input[k], a, "input").multiloop.alpha);
      benchmark::DoNotOptimize(loop_margins(l.output[k], a, "output").multiloop.alpha);
    }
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
    benchmark::RegisterBenchmark("Are/SB02MD_scaled", BM_Are_SB02MD_scaled)->Arg(n)->Unit(benchmark::kMicrosecond);
  }
  for (int n : {3, 8, 11, 16, 32, 64}) {
    benchmark::RegisterBenchmark("HinfNorm/hfc", BM_HinfNorm_hfc)->Arg(n)->Unit(benchmark::kMicrosecond);
    benchmark::RegisterBenchmark("HinfNorm/AB13DD", BM_HinfNorm_AB13DD)->Arg(n)->Unit(benchmark::kMicrosecond);
  }
  for (int n : {3, 8, 11, 16, 32, 64})
    benchmark::RegisterBenchmark("Are/interleaved20", BM_Are_interleaved)->Arg(n)->Unit(benchmark::kMillisecond);
  for (int n : {3, 8, 11, 16, 32, 64})
    benchmark::RegisterBenchmark("Are/interleaved20_scaled", BM_Are_interleaved_scaled)->Arg(n)->Unit(benchmark::kMillisecond);
  for (int n : {3, 8, 11, 16, 32, 64})
    benchmark::RegisterBenchmark("HinfNorm/interleaved20", BM_HinfNorm_interleaved)->Arg(n)->Unit(benchmark::kMillisecond);
  benchmark::RegisterBenchmark("GammaStarHelion/hfc", BM_GammaStarHelion_hfc)->Unit(benchmark::kMillisecond);
  benchmark::RegisterBenchmark("GammaStarHelion/SB02MD", BM_GammaStarHelion_SB02MD)->Unit(benchmark::kMillisecond);
  benchmark::RegisterBenchmark("MainJob/run_design", BM_MainJob)->Unit(benchmark::kMillisecond);
  benchmark::RegisterBenchmark("MainJob/certificates", BM_MainJob_certificates)->Unit(benchmark::kMillisecond);
  benchmark::RegisterBenchmark("MainJob/margins", BM_MainJob_margins)->Unit(benchmark::kMillisecond);
  benchmark::Initialize(&argc, argv);
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
