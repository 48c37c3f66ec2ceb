#pragma once
// SISO test loops from their transfer functions.
#include <vector>

#include "synthesis/state_space.hpp"

namespace hfc::testing {

/// Controllable canonical realisation of num(s)/den(s), coefficients lowest
/// power first; den monic (its last, highest, coefficient 1 is not read);
/// deg num < deg den.
inline StateSpace siso(const std::vector<double>& num_low_first, const std::vector<double>& den_low_first) {
  const int n = static_cast<int>(den_low_first.size()) - 1;
  StateSpace s{Eigen::MatrixXd::Zero(n, n), Eigen::MatrixXd::Zero(n, 1), Eigen::MatrixXd::Zero(1, n),
               Eigen::MatrixXd::Zero(1, 1)};
  for (int i = 0; i + 1 < n; ++i) s.A(i, i + 1) = 1;
  for (int i = 0; i < n; ++i) s.A(n - 1, i) = -den_low_first[i];
  s.B(n - 1, 0) = 1;
  for (std::size_t i = 0; i < num_low_first.size(); ++i) s.C(0, i) = num_low_first[i];
  return s;
}

}  // namespace hfc::testing
