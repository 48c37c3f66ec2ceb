#include "analysis/time_response.hpp"

#include <cmath>
#include <unsupported/Eigen/MatrixFunctions>

namespace hfc {

Trajectory simulate(const StateSpace& sys, const Eigen::VectorXd& x0,
                    const std::function<Eigen::VectorXd(double)>& input, double dt, double duration) {
  sys.check_dimensions("simulate");
  if (!(dt > 0) || !(duration > 0)) throw DesignError("simulate: dt and duration must be > 0");
  if (x0.size() != sys.states()) throw DesignError("simulate: x0 has the wrong size");
  const Eigen::Index n = sys.states(), m = sys.inputs();
  // exp([A B; 0 0] dt) = [Ad Bd; 0 I]
  Eigen::MatrixXd M = Eigen::MatrixXd::Zero(n + m, n + m);
  M.topLeftCorner(n, n) = sys.A * dt;
  M.topRightCorner(n, m) = sys.B * dt;
  const Eigen::MatrixXd E = M.exp();
  const Eigen::MatrixXd Ad = E.topLeftCorner(n, n), Bd = E.topRightCorner(n, m);
  const auto steps = static_cast<Eigen::Index>(std::llround(duration / dt));
  Trajectory tr;
  tr.t.resize(steps + 1);
  tr.x.resize(n, steps + 1);
  tr.u.resize(m, steps + 1);
  tr.y.resize(sys.outputs(), steps + 1);
  Eigen::VectorXd x = x0;
  for (Eigen::Index k = 0; k <= steps; ++k) {
    const double t = k * dt;
    const Eigen::VectorXd u = input(t);
    if (u.size() != m) throw DesignError("simulate: the input function returned the wrong size");
    tr.t[k] = t;
    tr.x.col(k) = x;
    tr.u.col(k) = u;
    tr.y.col(k) = sys.C * x + sys.D * u;
    x = Ad * x + Bd * u;
  }
  return tr;
}

double settling_time(const std::vector<double>& t, const Eigen::RowVectorXd& signal, double final_value,
                     double band) {
  for (Eigen::Index k = signal.size(); k-- > 0;)
    if (std::abs(signal[k] - final_value) > band) return k + 1 < signal.size() ? t[k + 1] : t[k];
  return 0.0;
}

}  // namespace hfc
