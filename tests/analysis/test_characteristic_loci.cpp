// Characteristic loci and the generalised Nyquist k range, checked against
// closed forms and against an independent sweep of closed-loop eigenvalues.
#include <gtest/gtest.h>

#include "analysis/characteristic_loci.hpp"
#include "analysis/frequency_response.hpp"
#include "analysis/loops.hpp"
#include "helion_fixture.hpp"
#include "random_systems.hpp"
#include "siso_systems.hpp"
#include "synthesis/feedforward.hpp"

namespace hfc {
namespace {

using testing::siso;

TEST(GeneralisedNyquist, TypeOneThirdOrderHasGainMarginSix) {
  // 1 / (s (s+1) (s+2)): s^3 + 3 s^2 + 2 s + k is stable for 0 < k < 6.
  const NyquistGainRange r = stabilising_gain_range(siso({1}, {0, 2, 3, 1}), 100);
  EXPECT_EQ(r.open_loop_axis_poles, 1);
  EXPECT_EQ(r.open_loop_rhp_poles, 0);
  ASSERT_EQ(r.critical_gains.size(), 1u);
  EXPECT_NEAR(r.critical_gains[0], 6.0, 1e-6);
  ASSERT_EQ(r.intervals.size(), 2u);
  EXPECT_TRUE(r.intervals[0].stable);
  EXPECT_FALSE(r.intervals[1].stable);
  EXPECT_EQ(r.intervals[1].nyquist_closed_loop_rhp, 2);
  EXPECT_TRUE(r.consistent());
}

TEST(GeneralisedNyquist, OpenLoopUnstablePlantNeedsAnEncirclement) {
  // (s+1) / (s (s-1)): s^2 + (k-1) s + k is stable for k > 1.
  const NyquistGainRange r = stabilising_gain_range(siso({1, 1}, {0, -1, 1}), 1000);
  EXPECT_EQ(r.open_loop_rhp_poles, 1);
  ASSERT_EQ(r.critical_gains.size(), 1u);
  EXPECT_NEAR(r.critical_gains[0], 1.0, 1e-6);
  // The indentation around the open-loop pole at 0 hides closed-loop poles
  // for tiny k (here s ~ k); that resolution limit is reported, and small.
  EXPECT_GT(r.k_resolution, 0.0);
  EXPECT_LT(r.k_resolution, 1e-3);
  EXPECT_DOUBLE_EQ(r.intervals.front().low, r.k_resolution);
  EXPECT_FALSE(r.intervals.front().stable);
  EXPECT_TRUE(r.intervals.back().stable);
  EXPECT_TRUE(r.consistent());
}

TEST(GeneralisedNyquist, PoleWithinToleranceOfTheAxisIsTreatedAsOnIt) {
  // A pole at +1e-13 is numerically at the origin: it must be indented, not counted in the RHP.
  const NyquistGainRange r = stabilising_gain_range(siso({1}, {-1e-13, 1 - 1e-13, 1}), 100);
  EXPECT_EQ(r.open_loop_axis_poles, 1);
  EXPECT_EQ(r.open_loop_rhp_poles, 0);
  EXPECT_TRUE(r.all_stable());
}

TEST(GeneralisedNyquist, HelionGin1IsStableForAllPositiveK) {
  // Section 2.4.1.3: k_p1 in (0, infinity); checked here to k = 1e4.
  const PlantSubsystem& p = testing::helion_model().subsystem("subsystem_1");
  const Eigen::MatrixXd F = testing::published("subsystem_1", "F");
  const Eigen::MatrixXd G = testing::published("subsystem_1", "G");
  const StateSpace g_in = append_integrator(closed_inner_loop(p.A, p.B, p.C, F, G));
  const NyquistGainRange r = stabilising_gain_range(g_in, 1e4);
  EXPECT_EQ(r.open_loop_axis_poles, 2);
  EXPECT_EQ(r.open_loop_rhp_poles, 0);
  EXPECT_TRUE(r.critical_gains.empty());
  EXPECT_TRUE(r.all_stable());
  EXPECT_TRUE(r.consistent());
  EXPECT_EQ(r.stabilising_set(), "(0, 10000]");
}

TEST(GeneralisedNyquist, AgreesWithAnEigenvalueSweepOnCoupledSystems) {
  for (int seed = 0; seed < 6; ++seed) {
    std::mt19937 rng(seed);
    StateSpace base = testing::random_stable_system(rng, 4, 2, 2, false);
    base.A *= 3.0;  // faster poles: finite gain margins within the sweep
    const StateSpace g = append_integrator(base);
    const double k_max = 1e3;
    const NyquistGainRange r = stabilising_gain_range(g, k_max);
    EXPECT_TRUE(r.consistent()) << "seed " << seed;
    for (double k : log_frequencies(1e-3, k_max, 300)) {
      bool near_edge = false;
      for (double c : r.critical_gains) near_edge = near_edge || std::abs(k - c) < 1e-3 * c;
      if (near_edge) continue;
      bool stable_by_intervals = false;
      for (const GainInterval& iv : r.intervals)
        if (k > iv.low && k <= iv.high) stable_by_intervals = iv.stable;
      EXPECT_EQ(stable_by_intervals, closed_loop_abscissa(g, k) < 0) << "seed " << seed << " k " << k;
    }
  }
}

TEST(CharacteristicLoci, CloseLociAreNotSwapped) {
  // T diag(1/(s+1), 1/(s+1.02)) T^-1: two loci that nearly coincide everywhere.
  const double p1 = 1.0, p2 = 1.02;
  Eigen::MatrixXd T(2, 2);
  T << 1, 0.7, -0.4, 1;
  StateSpace s{Eigen::MatrixXd(2, 2), T, T.inverse(), Eigen::MatrixXd::Zero(2, 2)};
  s.A << -p1, 0, 0, -p2;
  const CharacteristicLoci loci = characteristic_loci(s);
  for (Eigen::Index i = 0; i < 2; ++i) {
    int first = -1;
    for (std::size_t j = 0; j < loci.s.size(); ++j) {
      if (loci.piece[j] != ContourPiece::PositiveAxis || std::abs(loci.s[j]) > 1e3) continue;
      const std::complex<double> f1 = 1.0 / (loci.s[j] + p1), f2 = 1.0 / (loci.s[j] + p2);
      const int which = std::abs(loci.lambda(i, j) - f1) < std::abs(loci.lambda(i, j) - f2) ? 1 : 2;
      if (first < 0) first = which;
      ASSERT_EQ(which, first) << "locus " << i << " swapped at s = " << loci.s[j];
    }
  }
}

TEST(CharacteristicLoci, ContourIsClosedAndSymmetric) {
  const StateSpace s = siso({1}, {0, 2, 3, 1});
  const CharacteristicLoci loci = characteristic_loci(s);
  const std::size_t n = loci.s.size();
  ASSERT_GT(n, 100u);
  EXPECT_NEAR(std::abs(loci.s.front() - std::conj(loci.s.back())), 0.0, 1e-12);
  EXPECT_GT(loci.indentation_radius, 0.0);  // the pole at the origin is indented
  // Every sampled locus value is an eigenvalue of G at its point.
  for (std::size_t j = 0; j < n; j += 97)
    EXPECT_NEAR(std::abs(loci.lambda(0, j) - evaluate(s, loci.s[j])(0, 0)), 0.0,
                1e-9 * std::max(1.0, std::abs(loci.lambda(0, j))));
}

}  // namespace
}  // namespace hfc
