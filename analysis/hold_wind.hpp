#pragma once
// The steady wind a position hold rejects without dragging its reference
// (flight::CoordinationLayer::hold_drag_m): in a velocity mode with hold the
// held outputs' demand is the command plus K_p times the position error, and
// the band keeps that error within b per ground axis, dragging the reference
// where it would be more. In a steady wind the loop settles where every held
// output flies its command; the settled error is then affine in the command
// and the wind,
//   e = -(C_E M^-1 B G S K)^-1 (v_E + C_E M^-1 (B G v + E w)),   M = A + B F,
// (S K: the held outputs' K_p into the demand; v the demand, v_E its held
// part; w the body-frame wind on the disturbance inputs). Bounded over every
// heading and wind direction by the norms of its two maps, the settled
// horizontal error stays within the band, so nothing drags once settled, for
// every steady horizontal wind up to
//   W = (b - |N| |v_cmd|) / |Q|,
// |N|, |Q| the largest singular values of the maps from the horizontal
// command and wind (body u, v) to the held horizontal errors, stacked over
// the subsystems. Transients (a wind's onset, turbulence) and the GPS error's
// drag are not in it: a steady-state figure of the linear model, checked
// against a time simulation of the loop (tests/analysis).
#include <Eigen/Dense>
#include <string>
#include <vector>

namespace hfc::analysis {

/// One subsystem's loop as position hold closes it: the model (x' = A x +
/// B u + E w, outputs C x), the inner loop u = F x + G d, the outer gains
/// K_p per output, which outputs are held, and which outputs and
/// disturbance inputs are the horizontal body axes (index or -1).
struct HoldLoop {
  std::string key;
  Eigen::MatrixXd A, B, E, C, F, G;
  Eigen::VectorXd K_p;
  std::vector<Eigen::Index> held;   ///< outputs held (position hold's), in output order
  Eigen::Index out_u = -1, out_v = -1;    ///< outputs that are body u and v velocity
  Eigen::Index wind_u = -1, wind_v = -1;  ///< disturbance inputs that are body u and v wind
};

struct HoldWindAuthority {
  double band_m = 0, command_speed_m_s = 0;
  double command_gain = 0;  ///< |N|: settled horizontal error per m/s of command (s)
  double wind_gain = 0;     ///< |Q|: settled horizontal error per m/s of wind (s)
  /// W (m/s; 0 when the command alone uses the band; +inf when no wind reaches the held outputs).
  double steady_wind_m_s = 0;
  bool held_horizontal = false;  ///< both body u and v held somewhere (otherwise W is not defined: 0)
};

/// Throws std::invalid_argument naming the subsystem and field for sizes that
/// do not match, and for a loop without a settled state (M or the held
/// block singular). Only subsystems with held outputs count.
HoldWindAuthority hold_wind_authority(const std::vector<HoldLoop>& loops, double band_m, double command_speed_m_s);

/// The settled held errors of one loop (one per held output, m) for a body
/// demand `demand` (one per output) and a body wind on the disturbance inputs.
Eigen::VectorXd settled_hold_error(const HoldLoop& loop, const Eigen::VectorXd& demand, const Eigen::VectorXd& wind);

}  // namespace hfc::analysis
