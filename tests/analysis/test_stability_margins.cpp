// Stability margins against closed forms of first-, second- and third-order
// loops, the disk margin against a dense evaluation of |S - T| / 2, and the
// multiloop disk margin against its bounds.
#include <gtest/gtest.h>

#include <cmath>

#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "analysis/frequency_response.hpp"
#include "analysis/loops.hpp"
#include "analysis/stability_margins.hpp"
#include "design/margin_report.hpp"
#include "helion_fixture.hpp"
#include "random_systems.hpp"
#include "siso_systems.hpp"

namespace hfc {
namespace {

constexpr double kPi = 3.14159265358979323846;

using testing::siso;

// Tolerances: crossovers are bisected to 1e-14 in frequency, so the margins
// are good to ~1e-10; 1e-7 leaves room for the dense eigenvalue routines.
TEST(StabilityMargins, FirstOrderLoopHasInfiniteGainMarginAndPhaseMargin120) {
  // l = 2 / (s + 1): |l| = 1 at w = sqrt(3), angle -60 deg.
  const LoopMargins m = loop_margins(siso({2}, {1, 1}), {"u"}, "test").loops[0];
  EXPECT_TRUE(std::isinf(m.gain_margin_up_db) && m.gain_margin_up_db > 0);
  EXPECT_TRUE(std::isinf(m.gain_margin_down_db) && m.gain_margin_down_db < 0);
  EXPECT_NEAR(m.phase_crossover_frequency, std::sqrt(3.0), 1e-7);
  EXPECT_NEAR(m.phase_margin_deg, 120.0, 1e-7);
  EXPECT_NEAR(m.delay_margin_s, (120.0 * kPi / 180) / std::sqrt(3.0), 1e-7);
  // S - T = (1 - l) / (1 + l) peaks at w -> inf with 1: alpha = 2, the whole
  // gain range (0, inf) and 90 degrees.
  EXPECT_NEAR(m.disk_alpha, 2.0, 1e-6);
  EXPECT_NEAR(m.disk_phase_margin_deg, 90.0, 1e-3);
  EXPECT_TRUE(m.certified);
}

TEST(StabilityMargins, SecondOrderTypeOneLoopMatchesTheDampingFormula) {
  // l = wn^2 / (s (s + 2 zeta wn)): PM = atan(2 zeta / sqrt(sqrt(1 + 4 zeta^4) - 2 zeta^2)).
  const double wn = 3, zeta = 0.4;
  const LoopMargins m = loop_margins(siso({wn * wn}, {0, 2 * zeta * wn, 1}), {"u"}, "test").loops[0];
  const double root = std::sqrt(std::sqrt(1 + 4 * std::pow(zeta, 4)) - 2 * zeta * zeta);
  EXPECT_NEAR(m.phase_margin_deg, std::atan(2 * zeta / root) * 180 / kPi, 1e-7);
  EXPECT_NEAR(m.phase_crossover_frequency, wn * root, 1e-7);
  EXPECT_TRUE(std::isinf(m.gain_margin_up_db));
  EXPECT_TRUE(m.certified);
}

TEST(StabilityMargins, ThirdOrderTypeOneLoopHasGainMarginSixAtRootTwo) {
  // l = 1 / (s (s+1) (s+2)): closed loop s^3 + 3 s^2 + 2 s + k, stable for k < 6,
  // the pole pair at +-j sqrt(2); |l| = 1 where x = w^2 solves x^3 + 5x^2 + 4x - 1 = 0.
  const LoopMargins m = loop_margins(siso({1}, {0, 2, 3, 1}), {"u"}, "test").loops[0];
  EXPECT_NEAR(m.gain_margin_up_db, 20 * std::log10(6.0), 1e-7);
  EXPECT_NEAR(m.gain_margin_up_frequency, std::sqrt(2.0), 1e-7);
  EXPECT_TRUE(std::isinf(m.gain_margin_down_db));
  Eigen::Matrix3d companion;
  companion << -5, -4, 1, 1, 0, 0, 0, 1, 0;
  double x = 0;
  for (auto e : companion.eigenvalues())
    if (std::abs(e.imag()) < 1e-12 && e.real() > 0) x = e.real();
  const double wc = std::sqrt(x);
  EXPECT_NEAR(m.phase_crossover_frequency, wc, 1e-7);
  const double pm = 90 - (std::atan(wc) + std::atan(wc / 2)) * 180 / kPi;
  EXPECT_NEAR(m.phase_margin_deg, pm, 1e-7);
  EXPECT_NEAR(m.delay_margin_s, pm * kPi / 180 / wc, 1e-7);
  EXPECT_TRUE(m.certified);
  // The disk margin against a dense evaluation of |S - T| / 2 = |1 - l| / (2 |1 + l|).
  double peak = 0.5;  // w -> infinity: l -> 0
  for (double w : log_frequencies(1e-4, 1e3, 200000)) {
    const std::complex<double> s(0, w), l = 1.0 / (s * (s + 1.0) * (s + 2.0));
    peak = std::max(peak, std::abs(1.0 - l) / (2 * std::abs(1.0 + l)));
  }
  EXPECT_NEAR(m.disk_alpha, 1 / peak, 1e-6 / peak);
  // The disk's gain range lies inside the classical one.
  EXPECT_LT(m.disk_gain_high, 6.0);
}

TEST(StabilityMargins, OpenLoopUnstableLoopHasALowerGainMargin) {
  // l = 2 (s + 1) / (s (s - 1)): closed loop s^2 + (2k - 1) s + 2k, stable for k > 1/2.
  const LoopMargins m = loop_margins(siso({2, 2}, {0, -1, 1}), {"u"}, "test").loops[0];
  EXPECT_NEAR(m.gain_margin_down_db, 20 * std::log10(0.5), 1e-7);
  EXPECT_TRUE(std::isinf(m.gain_margin_up_db));
  EXPECT_TRUE(m.certified);
}

TEST(StabilityMargins, DiskToMarginsIsSeilersBalancedCase) {
  // sigma = 0: gain range ((2 - a)/(2 + a), (2 + a)/(2 - a)), phase 2 atan(a / 2).
  double lo = 0, hi = 0, ph = 0;
  disk_to_margins(0.75, 0.0, lo, hi, ph);
  EXPECT_NEAR(lo, 1.25 / 2.75, 1e-12);
  EXPECT_NEAR(hi, 2.75 / 1.25, 1e-12);
  EXPECT_NEAR(ph, 2 * std::atan(0.375) * 180 / kPi, 1e-9);
}

TEST(StabilityMargins, MultiloopDiskMarginLiesBetweenItsBounds) {
  std::mt19937 rng(11);
  for (int t = 0; t < 20; ++t) {
    // A stable closed loop: L = plant times a gain small enough.
    StateSpace L = testing::random_stable_system(rng, 4, 2, 2, false);
    L.B *= 0.3;
    if (!is_hurwitz(L.A - L.B * L.C)) continue;
    const BreakPointMargins b = loop_margins(L, {"a", "b"}, "test");
    const double loop_min = std::min(b.loops[0].disk_alpha, b.loops[1].disk_alpha);
    EXPECT_LE(b.multiloop.alpha_lower_bound, b.multiloop.alpha * (1 + 1e-9)) << t;
    EXPECT_LE(b.multiloop.alpha, loop_min * (1 + 1e-6)) << t;
  }
  // Decoupled channels: mu of a diagonal matrix is its largest entry, so the
  // multiloop margin is the smaller loop-at-a-time margin.
  StateSpace L{Eigen::MatrixXd::Zero(2, 2), Eigen::MatrixXd::Identity(2, 2), Eigen::MatrixXd::Identity(2, 2),
               Eigen::MatrixXd::Zero(2, 2)};
  L.A(0, 0) = -1, L.A(1, 1) = -3;
  L.C(0, 0) = 2, L.C(1, 1) = 5;
  const BreakPointMargins b = loop_margins(L, {"a", "b"}, "test");
  EXPECT_NEAR(b.multiloop.alpha, std::min(b.loops[0].disk_alpha, b.loops[1].disk_alpha), 1e-6);
}

// Octave's control package (margin(), on SLICOT's own routines underneath)
// as an independent implementation, on every loop-at-a-time loop of the
// shipped design: 2 subsystems x 2 break points x 2 channels. Octave returns
// one gain margin (the smallest distance to instability, as a factor) and the
// smallest phase margin with their frequencies. Tolerance 1e-6 relative: both
// locate crossings to near rounding; 1e-6 leaves room for Octave's own
// crossing search.
TEST(StabilityMargins, AgreeWithOctavesControlPackageOnTheHelionLoops) {
  const MarginReport rep = run_design(testing::helion_spec(), testing::helion_model());
  std::vector<StateSpace> loops;
  std::vector<const LoopMargins*> ours;
  for (std::size_t k = 0; k < rep.subsystems.size(); ++k) {
    const SubsystemReport& r = rep.subsystems[k];
    const PlantSubsystem& p = testing::helion_model().subsystem(r.key);
    const Eigen::VectorXd K_p = testing::helion_spec().subsystems[k].K_p;
    const StateSpace g_in = append_integrator(closed_inner_loop(p.A, p.B, p.C, r.hinf.F, r.G));
    const StateSpace L[2] = {plant_input_loop(p.A, p.B, p.C, r.hinf.F, r.G, K_p), outer_output_loop(g_in, K_p)};
    const BreakPointMargins* b[2] = {&r.margins_input, &r.margins_output};
    for (int q = 0; q < 2; ++q)
      for (Eigen::Index i = 0; i < 2; ++i) {
        loops.push_back(loop_at_a_time(L[q], i));
        ours.push_back(&b[q]->loops[static_cast<std::size_t>(i)]);
      }
  }
  const auto dir = std::filesystem::temp_directory_path() / ("hfc_test_margins_" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  const std::string script = (dir / "margins.m").string();
  {
    std::ofstream m(script);
    m.precision(17);
    m << "pkg load control\n";
    auto mat = [&](const char* name, const Eigen::MatrixXd& X) {
      m << name << " = [";
      for (Eigen::Index i = 0; i < X.rows(); ++i) {
        for (Eigen::Index j = 0; j < X.cols(); ++j) m << X(i, j) << (j + 1 < X.cols() ? " " : "");
        m << (i + 1 < X.rows() ? "; " : "");
      }
      m << "];\n";
    };
    for (const StateSpace& l : loops) {
      mat("A", l.A);
      mat("B", l.B);
      mat("C", l.C);
      m << "[g, p, wg, wp] = margin(ss(A, B, C, 0));\nprintf(\"%.17g %.17g %.17g %.17g\\n\", g, p, wg, wp);\n";
    }
  }
  FILE* pipe = popen(("octave-cli --no-gui --norc -q " + script + " 2>/dev/null").c_str(), "r");
  ASSERT_NE(pipe, nullptr);
  std::string out;
  char buf[4096];
  while (std::size_t n = std::fread(buf, 1, sizeof buf, pipe)) out.append(buf, n);
  pclose(pipe);
  std::istringstream in(out);
  for (std::size_t q = 0; q < loops.size(); ++q) {
    std::string t[4];
    ASSERT_TRUE(in >> t[0] >> t[1] >> t[2] >> t[3]) << "Octave (octave-cli with octave-control, scripts/install-deps.sh) gave: " << out;
    // strtod reads Octave's "Inf" and "NaN" (a NaN frequency: no phase crossover).
    const double g = std::strtod(t[0].c_str(), nullptr), p = std::strtod(t[1].c_str(), nullptr),
                 wg = std::strtod(t[2].c_str(), nullptr), wp = std::strtod(t[3].c_str(), nullptr);
    const LoopMargins& m = *ours[q];
    SCOPED_TRACE(m.channel);
    EXPECT_NEAR(m.phase_margin_deg, p, 1e-6 * std::abs(p));
    EXPECT_NEAR(m.phase_crossover_frequency, wp, 1e-6 * wp);
    if (std::isinf(g)) {
      EXPECT_TRUE(std::isinf(m.gain_margin_up_db) && std::isinf(m.gain_margin_down_db));
    } else {
      // Octave's one gain margin is the nearer of our two, in dB.
      const double g_db = 20 * std::log10(g);
      const double ours_db = std::abs(m.gain_margin_up_db - g_db) < std::abs(m.gain_margin_down_db - g_db) ? m.gain_margin_up_db
                                                                                                             : m.gain_margin_down_db;
      EXPECT_NEAR(ours_db, g_db, 1e-6 * std::abs(g_db));
      const double w_ours = ours_db == m.gain_margin_up_db ? m.gain_margin_up_frequency : m.gain_margin_down_frequency;
      EXPECT_NEAR(w_ours, wg, 1e-6 * wg);
    }
  }
}

TEST(StabilityMargins, AnUnstableLoopIsRefused) {
  EXPECT_THROW(loop_margins(siso({10}, {0, 2, 3, 1}), {"u"}, "test"), DesignError);
  EXPECT_THROW(loop_margins(siso({1}, {0, 2, 3, 1}), {"u", "v"}, "test"), DesignError);
}

}  // namespace
}  // namespace hfc
