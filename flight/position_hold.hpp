#pragma once
// The loops that position hold closes (CoordinationParameters::hold_axes): in
// the velocity modes the held axes close pc mode's position loop while every
// other output keeps its velocity demand. Per subsystem, with E the columns
// of its held outputs (x: role u, y: role v, z: role w; the heading, h: role
// r, whose integral is the heading as u's is the position) and K_E their K_p,
// around its inner loop A + B F, feedforward G and output matrix C:
//   [x; p_E]' = [A + B F, -B G E K_E; E' C, 0] [x; p_E]
// (the other outputs' demands are inputs, not feedback; the ground-to-body
// rotation is taken at constant heading, as for pc's loop). Holding every
// output of a subsystem is pc's loop, which the outer-loop design certified;
// any other subset is not, so the export certifies it and the onboard judge
// recomputes it.
#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <vector>

#include "flight/gain_set.hpp"

namespace hfc::flight {

/// The validation check a set with position hold carries (export and judge).
inline constexpr const char* kPositionHoldCheck = "coordination: position-hold loops Hurwitz (eigenvalues and Lyapunov agree)";

/// The outputs of subsystem `s` that `axes` hold, in output order.
inline std::vector<Eigen::Index> held_outputs(const SubsystemGains& s, std::uint8_t axes) {
  std::vector<Eigen::Index> held;
  for (std::size_t l = 0; l < s.outputs.size(); ++l) {
    const std::string& r = s.outputs[l].role;
    if ((r == "u" && (axes & kHoldX)) || (r == "v" && (axes & kHoldY)) || (r == "w" && (axes & kHoldZ)) || (r == "r" && (axes & kHoldHeading)))
      held.push_back(static_cast<Eigen::Index>(l));
  }
  return held;
}

/// The largest body-axis velocity demand in a velocity mode with hold: the
/// largest commanded speed plus the band's correction, horizontally band x
/// |(K_u, K_v)| over the held ones (the heading turns the ground-frame
/// correction into any body direction), vertically band x K_w. The envelope
/// monitor faults at |V_body| >= velocity_max on any axis, so both must stay below it.
struct HoldDemand {
  double horizontal_m_s = 0, vertical_m_s = 0;
};
inline HoldDemand position_hold_demand(const std::vector<SubsystemGains>& subsystems, std::uint8_t axes, double band_m, double command_speed_m_s) {
  double horizontal2 = 0, vertical = 0;
  for (const SubsystemGains& s : subsystems)
    for (const Eigen::Index l : held_outputs(s, static_cast<std::uint8_t>(axes & kHoldPosition))) {
      const double k = s.K_p(l);
      if (s.outputs[static_cast<std::size_t>(l)].role == "w") vertical = std::max(vertical, k);
      else horizontal2 += k * k;
    }
  return {command_speed_m_s + band_m * std::sqrt(horizontal2), command_speed_m_s + band_m * vertical};
}

/// The largest yaw-rate demand of heading hold (kHoldHeading): the velocity
/// modes command no yaw rate, so the band's correction alone, band x K_r (the
/// K_p of the output with role r); 0 without heading hold. The envelope
/// monitor faults at |omega_z| >= yaw_rate_max.
inline double heading_hold_yaw_rate_demand(const std::vector<SubsystemGains>& subsystems, std::uint8_t axes, double heading_band_rad) {
  if (!(axes & kHoldHeading)) return 0;
  double k = 0;
  for (const SubsystemGains& s : subsystems)
    for (const Eigen::Index l : held_outputs(s, kHoldHeading)) k = std::max(k, s.K_p(l));
  return heading_band_rad * k;
}

/// The largest speed a velocity mode commands. A leader: Vel's
/// |velocity_command|. A follower (formation_speed > 0: its bound's largest
/// speed, v_max for a ball, sqrt(dim) v_max for a box): the formation
/// velocity is the leader's velocity plus the cell controller's, and the
/// leader flies the same coordination parameters (one block per set), so the
/// fastest of them plus the bound.
inline double velocity_mode_speed(const CoordinationParameters& c, double formation_speed) {
  const double vel = c.velocity_command_m_s.norm();
  if (!(formation_speed > 0)) return vel;
  return formation_speed + std::max({vel, c.ascend_rate_m_s, c.descend_rate_m_s, c.zigzag_speed_m_s, c.circle_speed_m_s});
}
/// A formation bound's largest speed: v_max for a ball, sqrt(dim) v_max for a box.
inline double formation_bound_speed(double v_max, bool box, int dim) { return box ? v_max * std::sqrt(static_cast<double>(dim)) : v_max; }

/// The closed loop above. Preconditions (checked: an empty matrix otherwise):
/// A_cl n x n, B n x m, G m x p, C p x n, K_p p entries, each held index in [0, p).
inline Eigen::MatrixXd position_hold_loop(const Eigen::MatrixXd& A_cl, const Eigen::MatrixXd& B, const Eigen::MatrixXd& G,
                                          const Eigen::MatrixXd& C, const Eigen::VectorXd& K_p, const std::vector<Eigen::Index>& held) {
  const Eigen::Index n = A_cl.rows(), p = C.rows(), h = static_cast<Eigen::Index>(held.size());
  if (A_cl.cols() != n || B.rows() != n || G.rows() != B.cols() || G.cols() != p || C.cols() != n || K_p.size() != p) return {};
  Eigen::MatrixXd M = Eigen::MatrixXd::Zero(n + h, n + h);
  M.topLeftCorner(n, n) = A_cl;
  for (Eigen::Index j = 0; j < h; ++j) {
    const Eigen::Index l = held[static_cast<std::size_t>(j)];
    if (l < 0 || l >= p) return {};
    M.block(0, n + j, n, 1) = -K_p(l) * B * G.col(l);
    M.block(n + j, 0, 1, n) = C.row(l);
  }
  return M;
}

}  // namespace hfc::flight
