#include "synthesis/feedforward.hpp"

#include "synthesis/state_space.hpp"

namespace hfc {

Eigen::MatrixXd feedforward_gain(const Eigen::MatrixXd& A, const Eigen::MatrixXd& B,
                                 const Eigen::MatrixXd& C, const Eigen::MatrixXd& F) {
  const Eigen::MatrixXd Acl = A + B * F;
  const Eigen::FullPivLU<Eigen::MatrixXd> lu(Acl);
  if (!lu.isInvertible())
    throw DesignError("feedforward gain: A + B F is singular (closed inner loop has a pole at s = 0)");
  const Eigen::MatrixXd dc = C * lu.solve(B);
  if (dc.rows() != dc.cols())
    throw DesignError("feedforward gain: C (A+BF)^-1 B must be square (as many tracked outputs as inputs)");
  const Eigen::FullPivLU<Eigen::MatrixXd> lu_dc(dc);
  if (!lu_dc.isInvertible())
    throw DesignError("feedforward gain: the closed inner loop's DC gain C (A+BF)^-1 B is singular");
  return -lu_dc.inverse();
}

}  // namespace hfc
