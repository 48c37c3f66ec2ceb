#pragma once
// Seeded random test problems (deterministic across runs).
#include <Eigen/Dense>
#include <random>

#include "synthesis/state_space.hpp"

namespace hfc::testing {

inline Eigen::MatrixXd random_matrix(std::mt19937& rng, Eigen::Index r, Eigen::Index c) {
  std::normal_distribution<double> nd(0.0, 1.0);
  Eigen::MatrixXd m(r, c);
  for (Eigen::Index i = 0; i < r; ++i)
    for (Eigen::Index j = 0; j < c; ++j) m(i, j) = nd(rng);
  return m;
}

/// A stable A: a random matrix shifted so its spectral abscissa is -margin.
inline Eigen::MatrixXd random_stable(std::mt19937& rng, Eigen::Index n, double margin = 0.1) {
  Eigen::MatrixXd A = random_matrix(rng, n, n) / std::sqrt(static_cast<double>(n));
  const double a = spectral_abscissa(A);
  A.diagonal().array() -= a + margin;
  return A;
}

inline StateSpace random_stable_system(std::mt19937& rng, Eigen::Index n, Eigen::Index m, Eigen::Index p,
                                       bool with_d) {
  return {random_stable(rng, n), random_matrix(rng, n, m), random_matrix(rng, p, n),
          with_d ? Eigen::MatrixXd(0.3 * random_matrix(rng, p, m)) : Eigen::MatrixXd::Zero(p, m)};
}

}  // namespace hfc::testing
