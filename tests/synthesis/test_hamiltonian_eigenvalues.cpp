// Van Loan's square-reduced method for Hamiltonian eigenvalues: the reduction
// is an orthogonal symplectic similarity to [W X; 0 W'] with W Hessenberg, and
// lambda(W) are the squares of the Hamiltonian's eigenvalues (against LAPACK
// dgeev on the full matrix); an imaginary pair gives a real, negative mu.
#include <gtest/gtest.h>

#include <random>

#include "random_systems.hpp"
#include "synthesis/hamiltonian_eigenvalues.hpp"
#include "synthesis/lapack.hpp"

namespace hfc {
namespace {

Eigen::MatrixXd random_hamiltonian(std::mt19937& rng, int n) {
  const Eigen::MatrixXd A = testing::random_matrix(rng, n, n), B = testing::random_matrix(rng, n, n), C = testing::random_matrix(rng, n, n);
  Eigen::MatrixXd M(2 * n, 2 * n);
  M << A, B * B.transpose(), C * C.transpose(), -A.transpose();
  return M;
}

TEST(HamiltonianEigenvalues, SquaresOfTheFullEigenvaluesAndAZeroLowerBlock) {
  for (int n = 1; n <= 16; ++n) {
    std::mt19937 rng(40 + n);
    const Eigen::MatrixXd M = random_hamiltonian(rng, n);
    const double scale = (M * M).norm();
    double residual = -1;
    const Eigen::MatrixXd W = skew_hamiltonian_hessenberg(M * M, &residual);
    EXPECT_LE(residual, 1e-14 * scale) << "n = " << n;  // eps times a small multiple of ||N||
    for (Eigen::Index j = 0; j < W.cols(); ++j)
      for (Eigen::Index i = j + 2; i < W.rows(); ++i) EXPECT_EQ(W(i, j), 0.0);
    const Eigen::VectorXcd mu = hamiltonian_squared_eigenvalues(M), lambda = eigenvalues(M);
    ASSERT_EQ(mu.size(), n);
    // Each mu is the square of an eigenvalue of M, and every +-pair is hit once.
    std::vector<bool> used(static_cast<std::size_t>(2 * n));
    for (Eigen::Index i = 0; i < n; ++i) {
      std::size_t best = 0;
      double d = INFINITY;
      for (std::size_t k = 0; k < used.size(); ++k)
        if (!used[k] && std::abs(lambda[static_cast<Eigen::Index>(k)] * lambda[static_cast<Eigen::Index>(k)] - mu[i]) < d)
          d = std::abs(lambda[static_cast<Eigen::Index>(k)] * lambda[static_cast<Eigen::Index>(k)] - mu[i]), best = k;
      EXPECT_LE(d, 1e-12 * scale) << "n = " << n;
      used[best] = true;
      for (std::size_t k = 0; k < used.size(); ++k)  // its partner -lambda
        if (!used[k] && std::abs(lambda[static_cast<Eigen::Index>(k)] + lambda[static_cast<Eigen::Index>(best)]) <= 1e-8 * std::sqrt(scale)) {
          used[k] = true;
          break;
        }
    }
  }
}

TEST(HamiltonianEigenvalues, AnImaginaryPairGivesARealNegativeSquare) {
  // M = [A G; Q -A'] with eigenvalues +-2j and +-3 (a rotation block and a
  // hyperbolic one), hidden by an orthogonal symplectic change of basis diag(U, U).
  Eigen::MatrixXd M = Eigen::MatrixXd::Zero(4, 4);
  M(0, 2) = 2, M(2, 0) = -2;  // x0' = 2 p0, p0' = -2 x0: +-2j
  M(1, 1) = 3, M(3, 3) = -3;  // +-3
  std::mt19937 rng(5);
  const Eigen::MatrixXd U = Eigen::HouseholderQR<Eigen::MatrixXd>(testing::random_matrix(rng, 2, 2)).householderQ();
  Eigen::MatrixXd S = Eigen::MatrixXd::Zero(4, 4);
  S.topLeftCorner(2, 2) = U, S.bottomRightCorner(2, 2) = U;
  const Eigen::VectorXcd mu = hamiltonian_squared_eigenvalues(S.transpose() * M * S);
  std::vector<double> re = {mu[0].real(), mu[1].real()};
  std::sort(re.begin(), re.end());
  EXPECT_NEAR(re[0], -4, 1e-13);
  EXPECT_NEAR(re[1], 9, 1e-13);
  EXPECT_EQ(mu[0].imag(), 0.0);
  EXPECT_EQ(mu[1].imag(), 0.0);
}

}  // namespace
}  // namespace hfc
