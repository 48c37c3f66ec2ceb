#pragma once
// Formation-design figures (issue 7, part 2; Figs. 4.3-4.9 and 4.18-4.22 in
// style): the partition with its cell labels, and for every label the vertex
// values u(v_m) and the multi-affine field u(x) of eq. (4.4) / (4.16) in every
// cell that has a validated entry; one cell with all its labels side by side;
// the spherical partition in two projections (top view of the cone at the
// horizon, side view of the meridian half-plane through sector 1) with the
// projected fields.
//
// The input is the vertex table as the gain set carries it (flight::FormationGains:
// the partition, the labels, entry_of and the packed vertex values), so the same
// figures come from a design in memory and from a gain-set file.
#include <string>
#include <vector>

#include "flight/gain_set.hpp"
#include "plots/flight_figures.hpp"

namespace hfc::plots {

/// Every formation figure for `f` (2-D: the partition with labels, one figure
/// of all cells per label, one cell's labels; 3-D: the two projections of the
/// partition with each label's field). Panels only; FlightFigure::file is the
/// file name the figure is meant to be saved as.
/// Throws std::invalid_argument if the partition in `f` is not valid.
std::vector<FlightFigure> formation_figure_set(const flight::FormationGains& f);

/// formation_figure_set written to `dir` in `formats` (1000 x 1000 px for one
/// panel, 1500 x 750 for a pair, 1500 x 500 per row of three). Returns every file written.
std::vector<FigureFile> formation_figures(const flight::FormationGains& f, const std::string& dir, const FigureFormats& formats = {});

/// Arrow colours: vertex values u(v_m) and the interpolated field u(x) (BGR).
inline const cv::Scalar kVertexArrowColour(30, 30, 200), kFieldArrowColour(180, 60, 20);

}  // namespace hfc::plots
