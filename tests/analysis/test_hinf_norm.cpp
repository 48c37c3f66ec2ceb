// The exact H-infinity norm against closed forms, a frequency grid and SLICOT AB13DD.
#include <gtest/gtest.h>

#include "analysis/frequency_response.hpp"
#include "analysis/hinf_norm.hpp"
#include "oracle/slicot.hpp"
#include "random_systems.hpp"
#include "synthesis/lapack.hpp"

namespace hfc {
namespace {

TEST(HinfNorm, LightlyDampedResonanceClosedForm) {
  // w_n^2 / (s^2 + 2 z w_n s + w_n^2): peak 1 / (2 z sqrt(1 - z^2)) at w_n sqrt(1 - 2 z^2).
  const double z = 0.05, wn = 3.0;
  StateSpace s{Eigen::MatrixXd(2, 2), Eigen::MatrixXd(2, 1), Eigen::MatrixXd(1, 2), Eigen::MatrixXd::Zero(1, 1)};
  s.A << 0, 1, -wn * wn, -2 * z * wn;
  s.B << 0, wn * wn;
  s.C << 1, 0;
  const HinfNorm n = hinf_norm(s, 1e-10);
  EXPECT_NEAR(n.value(), 1 / (2 * z * std::sqrt(1 - z * z)), 1e-8);
  EXPECT_NEAR(n.peak_frequency, wn * std::sqrt(1 - 2 * z * z), 1e-4);
  EXPECT_LE(n.upper - n.lower, 2e-10 * n.lower * 1.0001);
}

TEST(HinfNorm, UnstableSystemIsRejected) {
  StateSpace s{Eigen::MatrixXd::Ones(1, 1), Eigen::MatrixXd::Ones(1, 1), Eigen::MatrixXd::Ones(1, 1),
               Eigen::MatrixXd::Zero(1, 1)};
  EXPECT_THROW(hinf_norm(s), DesignError);
}

class HinfNormRandom : public ::testing::TestWithParam<int> {};

// Tolerance 1e-8 relative: both methods converge to 1e-10; the rest is the
// conditioning of the singular value at the peak.
TEST_P(HinfNormRandom, MatchesSlicotAndBoundsTheGrid) {
  const int n = GetParam();
  for (int trial = 0; trial < 3; ++trial) {
    std::mt19937 rng(100 * n + trial);
    const StateSpace s = testing::random_stable_system(rng, n, 3, 2, trial == 1);
    const HinfNorm ours = hinf_norm(s, 1e-10);
    const oracle::SlicotNorm ref = oracle::slicot_linf_norm(s.A, s.B, s.C, s.D, 1e-10);
    EXPECT_NEAR(ours.value(), ref.value, 1e-8 * ref.value) << "n=" << n << " trial " << trial;
    // A grid can only find less.
    const HinfNorm grid = grid_peak_gain(s, 1e-3, 1e3, 2000);
    EXPECT_LE(grid.lower, ours.upper * (1 + 1e-12));
    // And the reported peak frequency attains the reported value.
    EXPECT_NEAR(sigma_max(s, ours.peak_frequency), ours.lower, 1e-12 * ours.lower);
  }
}

INSTANTIATE_TEST_SUITE_P(Sizes, HinfNormRandom, ::testing::Values(3, 8, 11, 16, 32, 64));

// Many small systems, with and without feedthrough, a fifth of them moved
// close to the imaginary axis (lightly damped: crossings crowd at the peaks):
// the square-reduced eigenvalues never lose a crossing that AB13DD sees.
TEST(HinfNorm, ManySmallRandomSystemsMatchSlicot) {
  for (int trial = 0; trial < 600; ++trial) {
    std::mt19937 rng(424242 + trial);
    const int n = 1 + trial % 24;
    StateSpace s = testing::random_stable_system(rng, n, 1 + trial % 4, 1 + (trial / 4) % 3, trial % 3 == 0);
    if (trial % 5 == 0) s.A -= 0.98 * eigenvalues(s.A).real().maxCoeff() * Eigen::MatrixXd::Identity(n, n);
    const double ours = hinf_norm(s, 1e-10).value();
    const double ref = oracle::slicot_linf_norm(s.A, s.B, s.C, s.D, 1e-10).value;
    EXPECT_NEAR(ours, ref, 1e-8 * ref) << "trial " << trial << ", n = " << n;
  }
}

// The same system in a random orthonormal basis (so that no solver sees the
// block structure the test built it with).
StateSpace in_random_basis(const StateSpace& s, unsigned seed) {
  std::mt19937 rng(seed);
  const auto n = s.states();
  const Eigen::MatrixXd Q = Eigen::HouseholderQR<Eigen::MatrixXd>(testing::random_matrix(rng, n, n)).householderQ();
  return {Q.transpose() * s.A * Q, Q.transpose() * s.B, s.C * Q, s.D};
}

// Two resonances 0.1 % apart: near the peak four crossings crowd together, the
// clustered case where the square-reduced eigenvalues are least accurate.
TEST(HinfNorm, TwoNearlyCoincidentResonancesMatchSlicot) {
  for (const double gap : {1e-3, 1e-5}) {
    StateSpace s{Eigen::MatrixXd::Zero(4, 4), Eigen::MatrixXd::Zero(4, 1), Eigen::MatrixXd::Zero(1, 4), Eigen::MatrixXd::Zero(1, 1)};
    const double z = 0.001;
    for (int k = 0; k < 2; ++k) {
      const double wn = 1 + k * gap;
      s.A(2 * k, 2 * k + 1) = 1, s.A(2 * k + 1, 2 * k) = -wn * wn, s.A(2 * k + 1, 2 * k + 1) = -2 * z * wn;
      s.B(2 * k + 1, 0) = wn * wn;
      s.C(0, 2 * k) = k ? 0.9 : 1.0;
    }
    const StateSpace t = in_random_basis(s, 3);
    const HinfNorm ours = hinf_norm(t, 1e-10);
    const double ref = oracle::slicot_linf_norm(t.A, t.B, t.C, t.D, 1e-10).value;
    EXPECT_NEAR(ours.value(), ref, 1e-8 * ref) << "gap " << gap;
    const HinfNorm grid = grid_peak_gain(t, 0.99, 1.01, 20001);
    EXPECT_LE(grid.lower, ours.upper * (1 + 1e-12)) << "gap " << gap;
  }
}

// The square-reduced method's weak spot: an eigenvalue of the Hamiltonian that
// is small against its norm carries an error ~ eps ||M||^2 / |lambda|. A
// resonance at 0.01 rad/s beside poles at -1000 (hidden by an orthogonal change
// of basis) and one at 1000 rad/s beside poles at -0.001: the closed-form peak.
TEST(HinfNorm, ResonancesFarFromTheOtherPolesKeepTheirClosedFormPeak) {
  for (const auto& [wn, fast] : {std::pair{0.01, -1000.0}, std::pair{1000.0, -0.001}}) {
    const double z = 0.02;
    StateSpace s{Eigen::MatrixXd::Zero(4, 4), Eigen::MatrixXd::Zero(4, 1), Eigen::MatrixXd::Zero(1, 4), Eigen::MatrixXd::Zero(1, 1)};
    s.A(0, 1) = 1, s.A(1, 0) = -wn * wn, s.A(1, 1) = -2 * z * wn;
    s.A(2, 2) = fast, s.A(3, 3) = 2 * fast;
    s.B << 0, wn * wn, 1, 1;
    s.C << 1, 0, 1e-3, 1e-3;  // the other modes contribute little near the resonance
    const StateSpace t = in_random_basis(s, 11);
    const HinfNorm ours = hinf_norm(t, 1e-10);
    const double ref = oracle::slicot_linf_norm(t.A, t.B, t.C, t.D, 1e-10).value;
    EXPECT_NEAR(ours.value(), ref, 1e-8 * ref) << "w_n = " << wn;
    EXPECT_NEAR(ours.peak_frequency, wn * std::sqrt(1 - 2 * z * z), 1e-3 * wn) << "w_n = " << wn;
    // Direct and Hessenberg evaluations of sigma agree to eps times the
    // conditioning of (j w I - A) here (~1e3 / (z w_n) at the slow resonance).
    EXPECT_NEAR(sigma_max(t, ours.peak_frequency), ours.value(), 1e-8 * ours.value());
  }
}

}  // namespace
}  // namespace hfc

namespace hfc {
namespace {

// States scaled by diag(10^(4 u)), u in [-1, 1]: the same transfer function
// in coordinates eight decades apart. The norm must come out as AB13DD gives
// it on the well-scaled realisation, within 1e-10 relative (AB13DD is asked
// for 1e-12, hfc for 1e-12: both well inside), and the certified bracket
// must contain it.
TEST(HinfNorm, BadlyScaledCoordinatesGiveTheWellScaledNorm) {
  std::mt19937 rng(99);
  std::uniform_real_distribution<double> u(-1, 1);
  for (int t = 0; t < 40; ++t) {
    const int n = 3 + t % 6;
    const StateSpace s = testing::random_stable_system(rng, n, 2, 2, t % 2 == 0);
    Eigen::VectorXd d(n);
    for (int i = 0; i < n; ++i) d[i] = std::pow(10.0, 4 * u(rng));
    // x = T z: A_z = T^-1 A T, B_z = T^-1 B, C_z = C T.
    const StateSpace bad{d.cwiseInverse().asDiagonal() * s.A * d.asDiagonal(), d.cwiseInverse().asDiagonal() * s.B,
                         s.C * d.asDiagonal(), s.D};
    const double ref = oracle::slicot_linf_norm(s.A, s.B, s.C, s.D, 1e-12).value;
    const HinfNorm h = hinf_norm(bad, 1e-12);
    EXPECT_NEAR(h.value(), ref, 1e-10 * ref) << "trial " << t;
    EXPECT_LE(h.lower, ref * (1 + 1e-12)) << "trial " << t;
    EXPECT_GE(h.upper, ref * (1 - 1e-12)) << "trial " << t;
  }
}

}  // namespace
}  // namespace hfc
