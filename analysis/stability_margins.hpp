#pragma once
// The stability margins flight-control engineers read off a loop, for a loop
// transfer L(s) (square, strictly proper, closed as u = -L u: I + L):
//
//  * loop-at-a-time, channel i broken with the others closed: classical gain
//    margins both ways (dB) with their phase-crossover frequencies, phase
//    margin (deg) and delay margin (s) at the gain crossover, and the disk
//    margin with skew sigma (Seiler, Packard and Gahinet, "An introduction to
//    disk margins", IEEE CSM 2020: alpha = 1 / ||S + (sigma - 1)/2||_inf, the
//    disk's gain interval and phase margin) -- what MATLAB's allmargin and
//    diskmargin report;
//  * multiloop: the disk margin for simultaneous independent perturbations of
//    every channel (diagonal complex Delta): alpha = 1 / sup_w mu(S + (sigma-1)/2 I),
//    with mu bounded above by D-scaling on a frequency grid (exact for up to
//    three channels at each frequency, Doyle 1982), and the guaranteed lower
//    bound 1 / ||S + (sigma - 1)/2 I||_inf (full complex Delta, exact norm).
//
// Each classical gain margin is certified twice: by the phase crossovers of
// the frequency response and by the eigenvalue certificate of the gains that
// keep the loop closed with k l(s) stable (gain_certificate.hpp).
#include <string>
#include <vector>

#include "synthesis/state_space.hpp"

namespace hfc {

struct LoopMargins {
  std::string channel;
  /// Gain increase (dB, > 0) and decrease (dB, < 0) to instability; +inf /
  /// -inf when none up to 1e6 / down to 0. Frequencies: where the loop closed
  /// with that gain has its imaginary-axis eigenvalue (rad/s).
  double gain_margin_up_db = 0, gain_margin_up_frequency = 0;
  double gain_margin_down_db = 0, gain_margin_down_frequency = 0;
  /// Smallest phase margin over the gain crossovers (|l(jw)| = 1), deg; +inf without a crossover.
  double phase_margin_deg = 0, phase_crossover_frequency = 0;
  /// Smallest delay that destabilises: min over crossovers of PM / w_c (s); +inf without one.
  double delay_margin_s = 0, delay_margin_frequency = 0;
  double disk_alpha = 0;                 ///< 1 / ||S + (sigma-1)/2||_inf
  double disk_gain_low = 0, disk_gain_high = 0;  ///< gain interval of the disk (factors)
  double disk_phase_margin_deg = 0;
  double disk_peak_frequency = 0;
  bool certified = false;  ///< frequency-domain and eigenvalue gain margins agree (1e-6 relative)
};

struct MultiloopDiskMargin {
  double alpha = 0;                ///< diagonal complex Delta (mu by D-scaling on the grid)
  double alpha_lower_bound = 0;    ///< full complex Delta: 1 / ||S + (sigma-1)/2 I||_inf, guaranteed
  double peak_frequency = 0;
  double gain_low = 0, gain_high = 0, phase_margin_deg = 0;  ///< of the disk alpha
};

struct BreakPointMargins {
  std::string where;               ///< e.g. "plant input (servo commands)"
  double skew = 0;
  std::vector<LoopMargins> loops;  ///< one per channel
  MultiloopDiskMargin multiloop;
  bool certified() const;
};

/// Preconditions: L square, D = 0, the loop I + L closed is stable (throws
/// DesignError otherwise: margins of an unstable loop mean nothing);
/// channel names one per channel.
BreakPointMargins loop_margins(const StateSpace& L, const std::vector<std::string>& channels,
                               const std::string& where, double skew = 0);

/// Channel i of L broken with the others closed: l_i = C_i (sI - (A - B_r C_r))^-1 B_i,
/// r the other channels (the SISO loop behind LoopMargins). Precondition: D = 0.
StateSpace loop_at_a_time(const StateSpace& L, Eigen::Index i);

/// The disk of alpha and skew as a gain interval and phase margin (deg).
void disk_to_margins(double alpha, double skew, double& gain_low, double& gain_high, double& phase_deg);

/// dB of a gain factor (+-inf kept).
double to_db(double gain);

}  // namespace hfc
