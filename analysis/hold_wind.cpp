#include "analysis/hold_wind.hpp"

#include <cmath>
#include <limits>
#include <stdexcept>

namespace hfc::analysis {

namespace {

void check_sizes(const HoldLoop& l) {
  const Eigen::Index n = l.A.rows(), m = l.B.cols(), p = l.C.rows(), q = l.E.cols();
  auto bad = [&](const char* field, const std::string& want) {
    throw std::invalid_argument("hold wind authority: " + l.key + ": " + field + " is not " + want);
  };
  if (l.A.cols() != n) bad("A", "square");
  if (l.B.rows() != n) bad("B", "A's rows");
  if (l.E.rows() != n) bad("E", "A's rows");
  if (l.C.cols() != n) bad("C", "A's columns wide");
  if (l.F.rows() != m || l.F.cols() != n) bad("F", "inputs x states");
  if (l.G.rows() != m || l.G.cols() != p) bad("G", "inputs x outputs");
  if (l.K_p.size() != p) bad("K_p", "one per output");
  for (Eigen::Index h : l.held)
    if (h < 0 || h >= p) bad("held", "a list of outputs");
  for (Eigen::Index o : {l.out_u, l.out_v})
    if (o >= p) bad("out_u/out_v", "an output");
  for (Eigen::Index w : {l.wind_u, l.wind_v})
    if (w >= q) bad("wind_u/wind_v", "a disturbance input");
}

// The settled state's parts: x = -M^-1 (B G (v + S K e) + E w) with C_E x = v_E.
struct Settle {
  Eigen::PartialPivLU<Eigen::MatrixXd> M, H;  // M = A + B F, H = C_E M^-1 B G S K
  Eigen::MatrixXd CE;
};
Settle settle(const HoldLoop& l) {
  const Eigen::Index k = static_cast<Eigen::Index>(l.held.size());
  Settle s;
  const Eigen::MatrixXd M = l.A + l.B * l.F;
  s.M.compute(M);
  if (!(std::abs(s.M.determinant()) > 1e-300) || s.M.rcond() < 1e-12)
    throw std::invalid_argument("hold wind authority: " + l.key + ": A + B F is singular: the inner loop has no settled state");
  s.CE.resize(k, l.C.cols());
  Eigen::MatrixXd SK = Eigen::MatrixXd::Zero(l.C.rows(), k);
  for (Eigen::Index j = 0; j < k; ++j) {
    s.CE.row(j) = l.C.row(l.held[static_cast<std::size_t>(j)]);
    SK(l.held[static_cast<std::size_t>(j)], j) = l.K_p(l.held[static_cast<std::size_t>(j)]);
  }
  const Eigen::MatrixXd H = s.CE * s.M.solve(l.B * l.G * SK);
  s.H.compute(H);
  if (k > 0 && s.H.rcond() < 1e-12)
    throw std::invalid_argument("hold wind authority: " + l.key + ": the held outputs' DC gain is singular: the hold has no settled error");
  return s;
}

Eigen::VectorXd settled(const HoldLoop& l, const Settle& s, const Eigen::VectorXd& v, const Eigen::VectorXd& w) {
  Eigen::VectorXd vE(static_cast<Eigen::Index>(l.held.size()));
  for (Eigen::Index j = 0; j < vE.size(); ++j) vE(j) = v(l.held[static_cast<std::size_t>(j)]);
  return -s.H.solve(vE + s.CE * s.M.solve(l.B * l.G * v + l.E * w));
}

}  // namespace

Eigen::VectorXd settled_hold_error(const HoldLoop& loop, const Eigen::VectorXd& demand, const Eigen::VectorXd& wind) {
  check_sizes(loop);
  if (demand.size() != loop.C.rows()) throw std::invalid_argument("hold wind authority: " + loop.key + ": demand is not one per output");
  if (wind.size() != loop.E.cols()) throw std::invalid_argument("hold wind authority: " + loop.key + ": wind is not one per disturbance input");
  return settled(loop, settle(loop), demand, wind);
}

HoldWindAuthority hold_wind_authority(const std::vector<HoldLoop>& loops, double band_m, double command_speed_m_s) {
  if (!(band_m > 0) || !(command_speed_m_s >= 0) || !std::isfinite(command_speed_m_s))
    throw std::invalid_argument("hold wind authority: the band must be positive and the command speed finite and non-negative");
  HoldWindAuthority a;
  a.band_m = band_m, a.command_speed_m_s = command_speed_m_s;
  // The maps from the horizontal command and wind (body u, v) to the held horizontal errors, stacked.
  std::vector<Eigen::RowVector2d> N_rows, Q_rows;
  bool u = false, v = false;
  for (const HoldLoop& l : loops) {
    check_sizes(l);
    if (l.held.empty()) continue;
    const Settle s = settle(l);
    Eigen::MatrixXd by_command(static_cast<Eigen::Index>(l.held.size()), 2), by_wind(by_command.rows(), 2);
    for (int axis = 0; axis < 2; ++axis) {
      const Eigen::Index out = axis == 0 ? l.out_u : l.out_v, dist = axis == 0 ? l.wind_u : l.wind_v;
      Eigen::VectorXd demand = Eigen::VectorXd::Zero(l.C.rows()), wind = Eigen::VectorXd::Zero(l.E.cols());
      if (out >= 0) demand(out) = 1;
      if (dist >= 0) wind(dist) = 1;
      by_command.col(axis) = settled(l, s, demand, Eigen::VectorXd::Zero(l.E.cols()));
      by_wind.col(axis) = settled(l, s, Eigen::VectorXd::Zero(l.C.rows()), wind);
    }
    for (std::size_t j = 0; j < l.held.size(); ++j) {
      const Eigen::Index h = l.held[j];
      if (h != l.out_u && h != l.out_v) continue;  // the vertical and the heading are not the drag's
      (h == l.out_u ? u : v) = true;
      N_rows.push_back(by_command.row(static_cast<Eigen::Index>(j)));
      Q_rows.push_back(by_wind.row(static_cast<Eigen::Index>(j)));
    }
  }
  a.held_horizontal = u && v;
  if (!a.held_horizontal) return a;
  Eigen::MatrixXd N(static_cast<Eigen::Index>(N_rows.size()), 2), Q(N.rows(), 2);
  for (Eigen::Index r = 0; r < N.rows(); ++r) N.row(r) = N_rows[static_cast<std::size_t>(r)], Q.row(r) = Q_rows[static_cast<std::size_t>(r)];
  a.command_gain = Eigen::JacobiSVD<Eigen::MatrixXd>(N).singularValues()(0);
  a.wind_gain = Eigen::JacobiSVD<Eigen::MatrixXd>(Q).singularValues()(0);
  const double left = band_m - a.command_gain * command_speed_m_s;
  a.steady_wind_m_s = left <= 0 ? 0 : a.wind_gain > 0 ? left / a.wind_gain : std::numeric_limits<double>::infinity();
  return a;
}

}  // namespace hfc::analysis
