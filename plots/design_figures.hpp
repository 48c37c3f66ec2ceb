#pragma once
// Design figures of Chapter 2 from the analysis results (issue 7, part 2):
// characteristic loci with the critical point -1/k (Fig. 2.8 style), the
// singular values of G22 with ||G22|| marked, and the Bode magnitude of every
// entry of a 2x2 G_in (Fig. 2.14).
#include <string>
#include <vector>

#include "analysis/characteristic_loci.hpp"
#include "analysis/hinf_norm.hpp"
#include "analysis/stability_margins.hpp"
#include "flight/gain_set.hpp"
#include "plots/figure.hpp"

namespace hfc::plots {

/// Signals as figures name them, "V_zb (m/s)", and the axis over them: the
/// quantity with every distinct unit, "output (m/s, rad/s)". `integral`: the
/// positions a velocity loop integrates them to, "integral of V_zb (m)" on a
/// "position (m, rad)" axis (a unit "X/s" integrates to "X", any other to "X s").
struct SignalLabels {
  std::vector<std::string> series;
  std::string axis;
};
SignalLabels signal_labels(const std::vector<flight::NamedUnit>& signals, bool integral);

/// Loci clipped to a view of half-width `view` around the origin (NaN breaks
/// where they leave it: they run to infinity on the indentation), and -1/k;
/// the view is widened to 1.25 / |k| where -1/k would fall outside it.
Panel loci_panel(const CharacteristicLoci& loci, double k, double view, const std::string& title);
/// The generalised-Nyquist contour near the origin, with its indentation around
/// the open-loop poles on the imaginary axis (first panel), and the loci's
/// images of that indentation: the large arcs the loci sweep at "infinity"
/// while s turns around an integrator, which close them (second panel).
std::vector<Panel> contour_panels(const CharacteristicLoci& loci, const std::string& title);
/// sigma_i(G(j w)) over [w_min, w_max] (log), with the exact norm as a dashed line.
Panel singular_value_panel(const StateSpace& G, const HinfNorm& norm, double w_min, double w_max,
                           const std::string& title);
/// Bode magnitude (dB) and phase (deg, unwrapped) of a SISO loop l(s) with
/// its margins marked: the gain crossover on 0 dB and the phase margin above
/// -180 deg, the gain margin at its phase crossover. Two panels.
std::vector<Panel> loop_bode_panels(const StateSpace& l, const LoopMargins& m, double w_min, double w_max,
                                    const std::string& title);
/// |G_ij(j w)| in dB for every entry, one panel each (row-major).
std::vector<Panel> bode_panels(const StateSpace& G, double w_min, double w_max, const std::string& name);

}  // namespace hfc::plots
