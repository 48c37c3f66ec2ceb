// The Riccati core against closed forms and against SLICOT SB02MD.
#include <gtest/gtest.h>

#include "oracle/slicot.hpp"
#include "random_systems.hpp"
#include "synthesis/hinf_state_feedback.hpp"
#include "synthesis/riccati.hpp"
#include "synthesis/state_space.hpp"

namespace hfc {
namespace {

TEST(Riccati, ScalarLqrClosedForm) {
  // a = 1, b = 1, q = 1, r = 1:  2p + 1 - p^2 = 0  ->  p = 1 + sqrt(2).
  const Eigen::MatrixXd one = Eigen::MatrixXd::Ones(1, 1);
  const LqrDesign d = lqr(one, one, one, one);
  EXPECT_NEAR(d.P(0, 0), 1 + std::sqrt(2.0), 1e-14);
  EXPECT_NEAR(d.F(0, 0), -(1 + std::sqrt(2.0)), 1e-14);
}

TEST(Riccati, ReportsImaginaryAxisEigenvalues) {
  // A = 0, S = 0, Q = 0: H = 0 has its whole spectrum on the axis.
  const Eigen::MatrixXd z = Eigen::MatrixXd::Zero(2, 2);
  const AreSolution s = solve_hamiltonian_are(z, z, z);
  EXPECT_FALSE(s.solved);
  EXPECT_NE(s.failure.find("imaginary axis"), std::string::npos) << s.failure;
}

TEST(Riccati, LqrRejectsUnstabilisablePlant) {
  // An unstable mode (+1) that u cannot reach.
  Eigen::MatrixXd A(2, 2), B(2, 1);
  A << 1, 0, 0, -1;
  B << 0, 1;
  EXPECT_THROW(lqr(A, B, Eigen::MatrixXd::Identity(2, 2), Eigen::MatrixXd::Ones(1, 1)), DesignError);
}

class RiccatiRandom : public ::testing::TestWithParam<int> {};

// Residual bound 1e-10 (relative, as defined in riccati.hpp) and agreement with
// SB02MD: both are backward-stable Schur methods, so their solutions may differ
// by about cond(ARE) * eps; on these well-scaled problems 1e-8 relative.
TEST_P(RiccatiRandom, LqrMatchesSlicotAndHasSmallResidual) {
  const int n = GetParam();
  std::mt19937 rng(1000 + n);
  const Eigen::MatrixXd A = testing::random_matrix(rng, n, n) / std::sqrt(double(n));
  const Eigen::MatrixXd B = testing::random_matrix(rng, n, std::max(1, n / 3));
  const Eigen::MatrixXd C = testing::random_matrix(rng, n, n);
  const Eigen::MatrixXd Q = C.transpose() * C / n + Eigen::MatrixXd::Identity(n, n);
  const Eigen::MatrixXd R = Eigen::MatrixXd::Identity(B.cols(), B.cols());
  const LqrDesign d = lqr(A, B, Q, R);
  EXPECT_LE(d.are.relative_residual, 1e-10);
  EXPECT_TRUE(is_hurwitz(A + B * d.F));
  const Eigen::MatrixXd X = oracle::slicot_care(A, B * B.transpose(), Q);
  EXPECT_LE((d.P - X).norm() / X.norm(), 1e-8);
}

// The H-infinity ARE (2.17) has an indefinite quadratic term; at gamma = 1.5
// gamma* (found by the gamma iteration) it is solvable and SB02MD must agree.
TEST_P(RiccatiRandom, IndefiniteHinfTermMatchesSlicot) {
  const int n = GetParam();
  std::mt19937 rng(2000 + n);
  HinfProblem p;
  p.A = testing::random_matrix(rng, n, n) / std::sqrt(double(n));
  p.B = testing::random_matrix(rng, n, std::max(1, n / 2));
  p.E = testing::random_matrix(rng, n, 2);
  p.C = Eigen::MatrixXd::Zero(n + p.B.cols(), n);
  p.C.topRows(n).setIdentity();
  p.D = Eigen::MatrixXd::Zero(n + p.B.cols(), p.B.cols());
  p.D.bottomRows(p.B.cols()).setIdentity();
  const double gamma = 1.5 * design_hinf_state_feedback(p).gamma_star;
  const Eigen::MatrixXd S = p.B * p.B.transpose() - p.E * p.E.transpose() / (gamma * gamma);
  const Eigen::MatrixXd Q = Eigen::MatrixXd::Identity(n, n);
  const AreSolution s = solve_hamiltonian_are(p.A, S, Q);
  ASSERT_TRUE(s.solved) << s.failure;
  EXPECT_LE(s.relative_residual, 1e-10);
  const Eigen::MatrixXd X = oracle::slicot_care(p.A, S, Q);
  EXPECT_LE((s.P - X).norm() / X.norm(), 1e-8);
}

INSTANTIATE_TEST_SUITE_P(Sizes, RiccatiRandom, ::testing::Values(3, 8, 11, 16, 32, 64));

}  // namespace
}  // namespace hfc
