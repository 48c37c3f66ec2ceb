#pragma once
// Time responses of LTI systems with piecewise-constant inputs, integrated
// exactly (zero-order-hold discretisation by the matrix exponential), and the
// figures of merit of Section 2.4: settling time and peaks.
#include <Eigen/Dense>
#include <functional>
#include <vector>

#include "synthesis/state_space.hpp"

namespace hfc {

struct Trajectory {
  std::vector<double> t;
  Eigen::MatrixXd x;  ///< states x samples
  Eigen::MatrixXd u;  ///< inputs x samples (as applied over [t_k, t_k+1))
  Eigen::MatrixXd y;  ///< outputs x samples
};

/// Simulates x' = A x + B u(t), y = C x + D u from x0 over [0, duration] with step dt.
Trajectory simulate(const StateSpace& sys, const Eigen::VectorXd& x0,
                    const std::function<Eigen::VectorXd(double)>& input, double dt, double duration);

/// Last time at which |signal - final| exceeds band (absolute), i.e. the time from
/// which the signal stays within the band; 0 if it always does.
double settling_time(const std::vector<double>& t, const Eigen::RowVectorXd& signal, double final_value,
                     double band);

}  // namespace hfc
