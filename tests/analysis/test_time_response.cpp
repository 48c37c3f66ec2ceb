#include <gtest/gtest.h>

#include "analysis/time_response.hpp"

namespace hfc {
namespace {

TEST(TimeResponse, ExactForFirstOrderStep) {
  // x' = -2 x + 2 u, u = 1: x = 1 - exp(-2 t); ZOH is exact for constant input.
  StateSpace s{Eigen::MatrixXd::Constant(1, 1, -2), Eigen::MatrixXd::Constant(1, 1, 2), Eigen::MatrixXd::Ones(1, 1),
               Eigen::MatrixXd::Zero(1, 1)};
  const Trajectory tr = simulate(s, Eigen::VectorXd::Zero(1), [](double) { return Eigen::VectorXd::Ones(1); }, 0.01, 5);
  for (std::size_t k = 0; k < tr.t.size(); k += 37) EXPECT_NEAR(tr.y(0, k), 1 - std::exp(-2 * tr.t[k]), 1e-12);
  // 2 % band: exp(-2 t) = 0.02 at t = ln(50)/2 = 1.956 s; sampled at 0.01 s.
  EXPECT_NEAR(settling_time(tr.t, tr.y.row(0), 1.0, 0.02), std::log(50.0) / 2, 0.011);
}

TEST(TimeResponse, RejectsBadStep) {
  StateSpace s{Eigen::MatrixXd::Zero(1, 1), Eigen::MatrixXd::Zero(1, 1), Eigen::MatrixXd::Zero(1, 1),
               Eigen::MatrixXd::Zero(1, 1)};
  EXPECT_THROW(simulate(s, Eigen::VectorXd::Zero(1), [](double) { return Eigen::VectorXd::Zero(1); }, 0, 1),
               DesignError);
}

}  // namespace
}  // namespace hfc
