#include "analysis/loops.hpp"

namespace hfc {

StateSpace closed_inner_loop(const Eigen::MatrixXd& A, const Eigen::MatrixXd& B,
                             const Eigen::MatrixXd& C, const Eigen::MatrixXd& F,
                             const Eigen::MatrixXd& G) {
  StateSpace s{A + B * F, B * G, C, Eigen::MatrixXd::Zero(C.rows(), G.cols())};
  s.check_dimensions("closed inner loop");
  return s;
}

StateSpace closed_outer_loop(const Eigen::MatrixXd& A, const Eigen::MatrixXd& B, const Eigen::MatrixXd& C,
                             const Eigen::MatrixXd& F, const Eigen::MatrixXd& G, const Eigen::VectorXd& K_p) {
  const Eigen::Index n = A.rows(), y = C.rows(), m = B.cols();
  const Eigen::MatrixXd K = K_p.asDiagonal();
  StateSpace cl;
  cl.A = Eigen::MatrixXd::Zero(n + y, n + y);
  cl.A.topLeftCorner(n, n) = A + B * F;
  cl.A.topRightCorner(n, y) = -B * G * K;
  cl.A.bottomLeftCorner(y, n) = C;
  cl.B = Eigen::MatrixXd::Zero(n + y, y);
  cl.B.topRows(n) = B * G * K;
  cl.C = Eigen::MatrixXd::Zero(y + m, n + y);
  cl.C.topRightCorner(y, y).setIdentity();
  cl.C.bottomLeftCorner(m, n) = F;
  cl.C.bottomRightCorner(m, y) = -G * K;
  cl.D = Eigen::MatrixXd::Zero(y + m, y);
  cl.D.bottomRows(m) = G * K;
  cl.check_dimensions("closed outer loop");
  return cl;
}

StateSpace append_integrator(const StateSpace& sys) {
  const Eigen::Index n = sys.states(), m = sys.inputs(), p = sys.outputs();
  StateSpace s;
  s.A = Eigen::MatrixXd::Zero(n + p, n + p);
  s.A.topLeftCorner(n, n) = sys.A;
  s.A.bottomLeftCorner(p, n) = sys.C;
  s.B.resize(n + p, m);
  s.B << sys.B, sys.D;
  s.C = Eigen::MatrixXd::Zero(p, n + p);
  s.C.rightCols(p).setIdentity();
  s.D = Eigen::MatrixXd::Zero(p, m);
  return s;
}


namespace {
// x' = A x + B u, y = C x + D u with u = M w - K y; returns w -> sign * y.
// With D, y = L (C x + D M w), L = (I + D K)^-1.
StateSpace feedback_loop(const StateSpace& G, const Eigen::MatrixXd& K, const Eigen::MatrixXd& M, double sign) {
  const Eigen::Index p = G.outputs();
  const Eigen::MatrixXd L = (Eigen::MatrixXd::Identity(p, p) + G.D * K).inverse();
  StateSpace s;
  s.A = G.A - G.B * K * L * G.C;
  s.B = G.B * M - G.B * K * L * G.D * M;
  s.C = sign * L * G.C;
  s.D = sign * L * G.D * M;
  return s;
}
}  // namespace

StateSpace unity_feedback(const StateSpace& G, const Eigen::MatrixXd& K) { return feedback_loop(G, K, K, 1.0); }

StateSpace deviation_loop_g22(const StateSpace& G, const Eigen::MatrixXd& K) {
  return feedback_loop(G, K, Eigen::MatrixXd::Identity(G.inputs(), G.inputs()), -1.0);
}

StateSpace plant_input_loop(const Eigen::MatrixXd& A, const Eigen::MatrixXd& B, const Eigen::MatrixXd& C,
                            const Eigen::MatrixXd& F, const Eigen::MatrixXd& G, const Eigen::VectorXd& K_p) {
  const Eigen::Index n = A.rows(), y = C.rows(), m = B.cols();
  if (F.rows() != m || F.cols() != n || G.rows() != m || G.cols() != y || K_p.size() != y || C.cols() != n || B.rows() != n)
    throw DesignError("plant input loop: A, B, C, F, G and K_p do not conform");
  StateSpace L;
  L.A = Eigen::MatrixXd::Zero(n + y, n + y);
  L.A.topLeftCorner(n, n) = A;
  L.A.bottomLeftCorner(y, n) = C;
  L.B = Eigen::MatrixXd::Zero(n + y, m);
  L.B.topRows(n) = B;
  L.C.resize(m, n + y);
  L.C << -F, G * K_p.asDiagonal();
  L.D = Eigen::MatrixXd::Zero(m, m);
  return L;
}

StateSpace outer_output_loop(const StateSpace& G_in, const Eigen::VectorXd& K_p) {
  if (K_p.size() != G_in.inputs()) throw DesignError("outer output loop: K_p must have one entry per input of G_in");
  return {G_in.A, G_in.B * K_p.asDiagonal(), G_in.C, G_in.D * K_p.asDiagonal()};
}

}  // namespace hfc
