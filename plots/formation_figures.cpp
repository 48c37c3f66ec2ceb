#include "plots/formation_figures.hpp"

#include <cmath>
#include <filesystem>
#include <iomanip>
#include <sstream>
#include <stdexcept>

#include "synthesis/formation/cell_controllers.hpp"
#include "synthesis/formation/polar_partition.hpp"
#include "synthesis/formation/spherical_partition.hpp"

namespace hfc::plots {
namespace {

using formation::CellIndex;
using formation::PolarPartition;
using formation::SphericalCellIndex;
using formation::SphericalPartition;

constexpr int kSize = 1000;           // square single-panel figures
const cv::Scalar kGridLine(170, 170, 170);

std::string fixed(double x, int digits) {
  std::ostringstream s;
  s << std::setprecision(digits) << x;
  return s.str();
}

// The vertex values of (cell, label) in the packed table, or nullptr.
const double* entry_values(const flight::FormationGains& f, int cell, std::size_t label) {
  const int e = f.entry_of.at(static_cast<std::size_t>(cell) * f.labels.size() + label);
  return e < 0 ? nullptr : &f.values.at(static_cast<std::size_t>(e) * static_cast<std::size_t>(f.vertices * f.dim));
}

struct LabelTally {
  int cells = 0;
  double smallest_margin = INFINITY;
};
LabelTally tally(const flight::FormationGains& f, std::size_t label) {
  LabelTally t;
  for (int c = 0; c < f.cells; ++c) {
    const int e = f.entry_of[static_cast<std::size_t>(c) * f.labels.size() + label];
    if (e >= 0) ++t.cells, t.smallest_margin = std::min(t.smallest_margin, f.margin.at(static_cast<std::size_t>(e)));
  }
  return t;
}
std::string label_title(const flight::FormationGains& f, std::size_t label) {
  const LabelTally t = tally(f, label);
  return f.labels[label] + ": " + std::to_string(t.cells) + " cells" +
         (t.cells ? ", smallest margin " + fixed(t.smallest_margin, 3) : std::string());
}

Series grid_line() {
  Series s;
  s.colour = kGridLine;
  s.thickness = 1;
  return s;
}
Series arc(double radius, double a0, double a1, int n) {
  Series s = grid_line();
  for (int k = 0; k <= n; ++k) {
    const double a = a0 + (a1 - a0) * k / n;
    s.x.push_back(radius * std::cos(a));
    s.y.push_back(radius * std::sin(a));
  }
  return s;
}
Series segment(double x0, double y0, double x1, double y1) {
  Series s = grid_line();
  s.x = {x0, x1};
  s.y = {y0, y1};
  return s;
}
// Every x-y figure of plots/ shows east to the right and north up
// (flight_figures.hpp): a NED (north, east) point or vector plots as (east, north).
Eigen::Vector2d plotted(const Eigen::Vector2d& ned) { return {ned.y(), ned.x()}; }

// An arrow from `at` to `at + u`, both in the panel's coordinates.
void add_arrow(Series& s, const Eigen::Vector2d& at, const Eigen::Vector2d& u) {
  s.x.push_back(at.x()), s.y.push_back(at.y()), s.u.push_back(u.x()), s.v.push_back(u.y());
}

Series arrows(const cv::Scalar& colour, const std::string& label) {
  Series s;
  s.line = false;
  s.thickness = 0;
  s.colour = colour;
  s.label = label;
  return s;
}

// Pixels per metre in a square panel of `panel_px` showing [-R, R] (5 % padding
// each side), for deciding which cell labels fit.
double pixels_per_metre(double R, int panel_px) { return (panel_px - 90.0) / (2.2 * R); }
// Figure sizes: a single square panel, a pair side by side, or a grid of three columns.
cv::Size figure_size(int rows, int cols) {
  if (cols == 1) return {kSize, kSize};
  if (rows == 1 && cols == 2) return {1500, 750};
  return {1500, 500 * rows};
}

// A note at `at` (panel coordinates) where its text fits inside a cell of the given extent in metres.
void note_if_it_fits(Panel& p, const Eigen::Vector2d& at, const std::string& text, double across_m, double along_m, double ppm) {
  Note n{at.x(), at.y(), text, 0.33};
  const cv::Size sz = note_size(n);
  if (sz.width < 0.9 * across_m * ppm && sz.height < 0.8 * along_m * ppm) p.notes.push_back(std::move(n));
}

Panel square_panel(const std::string& title) {
  Panel p;
  p.title = title;
  p.x.label = "east (m)";
  p.y.label = "north (m)";
  p.equal_aspect = true;
  return p;
}

// ---- 2-D: polar partition --------------------------------------------------

// A cell's point at local coordinates (lambda_r, lambda_theta), NED (north, east).
Eigen::Vector2d polar_point(const PolarPartition& p, const CellIndex& c, double lr, double lt) {
  const double r = p.r(c.ring) + lr * p.ring_width(), th = p.theta(c.sector) + lt * p.sector_width();
  return {r * std::cos(th), r * std::sin(th)};
}
int polar_cell_number(const PolarPartition& p, const CellIndex& c) { return (c.ring - 1) * p.sectors() + (c.sector - 1); }
// Arrow length per m/s: 40 % of the cell's smaller extent at |u| = v_max.
double polar_arrow_scale(const PolarPartition& p, const CellIndex& c, double v_max) {
  const double mid = p.r(c.ring) + 0.5 * p.ring_width();
  return 0.4 * std::min(p.ring_width(), mid * p.sector_width()) / v_max;
}
Eigen::Vector2d vertex_value(const double* u, int m) { return {u[2 * m], u[2 * m + 1]}; }
Eigen::Vector2d field_2d(const double* u, double lr, double lt) {
  const auto w = formation::multi_affine_weights(lr, lt);
  Eigen::Vector2d s = Eigen::Vector2d::Zero();
  for (int m = 0; m < 4; ++m) s += w[static_cast<std::size_t>(m)] * vertex_value(u, m);
  return s;
}

void polar_figures(const flight::FormationGains& f, std::vector<FlightFigure>& out) {
  const PolarPartition p(f.R_m, f.n_r, f.n_theta, formation::parse_count_convention(f.convention));
  if (p.cell_count() != f.cells) throw std::invalid_argument("formation figures: the partition has " + std::to_string(p.cell_count()) +
                                                             " cells, the vertex table " + std::to_string(f.cells));
  const double ppm = pixels_per_metre(p.horizon_radius(), kSize);
  const std::vector<Series> grid = partition_lines(partition_overlay(f), true);
  {
    Panel whole = square_panel("polar partition R_m = " + fixed(p.horizon_radius(), 4) + " m, " + std::to_string(p.rings()) + " rings x " +
                               std::to_string(p.sectors()) + " sectors; cell labels i,j of R(i,j) where they fit");
    whole.series = grid;
    for (int i = 1; i <= p.rings(); ++i)
      for (int j = 1; j <= p.sectors(); ++j) {
        const double mid = p.r(i) + 0.5 * p.ring_width();
        note_if_it_fits(whole, plotted(polar_point(p, {i, j}, 0.5, 0.5)), std::to_string(i) + "," + std::to_string(j), mid * p.sector_width(),
                        p.ring_width(), ppm);
      }
    out.push_back({"formation_partition.png", "the polar partition with its cell labels", {whole}, 1, 1});
  }
  // Every label over the whole partition: each cell's own vertex values drawn
  // just inside its corners (neighbouring cells' values differ at a shared
  // vertex), and the field at the cell centre.
  for (std::size_t l = 0; l < f.labels.size(); ++l) {
    Panel q = square_panel(label_title(f, l) + "; arrows 0.4 x cell size at v_max");
    q.series = grid;
    Series vertices = arrows(kVertexArrowColour, "u(v_m), corners"), field = arrows(kFieldArrowColour, "u(x), centre");
    for (int i = 1; i <= p.rings(); ++i)
      for (int j = 1; j <= p.sectors(); ++j) {
        const CellIndex c{i, j};
        const double* u = entry_values(f, polar_cell_number(p, c), l);
        if (!u) continue;
        const double s = polar_arrow_scale(p, c, f.v_max_m_s);
        for (int m = 0; m < 4; ++m)
          add_arrow(vertices, plotted(polar_point(p, c, (m & 1) ? 0.88 : 0.12, (m & 2) ? 0.88 : 0.12)), plotted(s * vertex_value(u, m)));
        add_arrow(field, plotted(polar_point(p, c, 0.5, 0.5)), plotted(s * field_2d(u, 0.5, 0.5)));
      }
    q.series.push_back(std::move(vertices));
    q.series.push_back(std::move(field));
    out.push_back({"formation_field_" + std::to_string(l) + ".png", "label " + f.labels[l] + " in every cell: vertex values and field", {q}, 1, 1});
  }
  // One cell, every label side by side (vertex values at the vertices, field on a grid).
  const CellIndex cell{std::min(2, p.rings()), 1};
  std::vector<Panel> panels;
  for (std::size_t l = 0; l < f.labels.size(); ++l) {
    const double* u = entry_values(f, polar_cell_number(p, cell), l);
    Panel q = square_panel("R(" + std::to_string(cell.ring) + "," + std::to_string(cell.sector) + ") " + f.labels[l] + (u ? "" : ": no entry"));
    Series outline;
    for (const auto& [lr, lt] : {std::pair{0.0, 0.0}, {1.0, 0.0}, {1.0, 0.5}, {1.0, 1.0}, {0.0, 1.0}, {0.0, 0.5}, {0.0, 0.0}}) {
      const Eigen::Vector2d x = plotted(polar_point(p, cell, lr, lt));
      outline.x.push_back(x.x()), outline.y.push_back(x.y());
    }
    outline.colour = cv::Scalar(0, 0, 0);
    outline.thickness = 1;
    q.series.push_back(std::move(outline));
    if (u) {
      const double s = 0.5 * polar_arrow_scale(p, cell, f.v_max_m_s);
      Series vertices = arrows(kVertexArrowColour, "u(v_m)"), field = arrows(kFieldArrowColour, "u(x)");
      for (int a = 1; a <= 4; ++a)
        for (int b = 1; b <= 4; ++b)
          add_arrow(field, plotted(polar_point(p, cell, a / 5.0, b / 5.0)), plotted(s * field_2d(u, a / 5.0, b / 5.0)));
      for (int m = 0; m < 4; ++m) add_arrow(vertices, plotted(p.vertex(cell, m)), plotted(s * vertex_value(u, m)));
      q.series.push_back(std::move(field));
      q.series.push_back(std::move(vertices));
    }
    panels.push_back(std::move(q));
  }
  const int cols = 3, rows = (static_cast<int>(panels.size()) + cols - 1) / cols;
  out.push_back({"formation_cell.png", "every label in R(" + std::to_string(cell.ring) + "," + std::to_string(cell.sector) + "): vertex values and field",
                 std::move(panels), rows, cols});
}

// ---- 3-D: spherical partition in two projections -----------------------------

// The projections: the top view of the cone at the horizon (points at its mid
// polar angle, horizontal components) and the side view of the meridian
// half-plane through sector 1's middle (rho = horizontal distance, up).
struct Projections {
  const SphericalPartition& p;
  int cone;      // the cone of the top view
  double theta;  // the meridian of the side view
  double phi_mid() const { return p.phi(cone) + 0.5 * (p.phi(cone + 1) - p.phi(cone)); }
};

Panel top_panel(const Projections& v, const std::string& title) {
  Panel q = square_panel(title);
  const double s = std::sin(v.phi_mid());
  for (int i = 2; i <= v.p.rings() + 1; ++i) q.series.push_back(arc(v.p.r(i) * s, 0, 2 * M_PI, 180));
  for (int j = 1; j <= v.p.sectors(); ++j) {
    const Eigen::Vector2d end = plotted(v.p.horizon_radius() * s * Eigen::Vector2d(std::cos(v.p.theta(j)), std::sin(v.p.theta(j))));
    q.series.push_back(segment(0, 0, end.x(), end.y()));
  }
  return q;
}
Panel side_panel(const Projections& v, const std::string& title) {
  Panel q = square_panel(title);
  q.x.label = "horizontal distance in the meridian plane (m)";
  q.y.label = "up (m)";
  for (int i = 2; i <= v.p.rings() + 1; ++i) q.series.push_back(arc(v.p.r(i), -M_PI / 2, M_PI / 2, 90));
  for (int k = 1; k <= v.p.cones() + 1; ++k)
    q.series.push_back(segment(0, 0, v.p.horizon_radius() * std::sin(v.p.phi(k)), v.p.horizon_radius() * std::cos(v.p.phi(k))));
  // Keep the half-plane square with the full circle's scale.
  q.x.min = -0.1 * v.p.horizon_radius();
  q.x.max = 1.1 * v.p.horizon_radius();
  q.y.min = -1.1 * v.p.horizon_radius();
  q.y.max = 1.1 * v.p.horizon_radius();
  return q;
}
Eigen::Vector3d spherical_point(const SphericalPartition& p, const SphericalCellIndex& c, double lr, double lt, double lp) {
  return SphericalPartition::cartesian(p.r(c.ring) + lr * (p.r(c.ring + 1) - p.r(c.ring)),
                                       p.theta(c.sector) + lt * (p.theta(c.sector + 1) - p.theta(c.sector)),
                                       p.phi(c.cone) + lp * (p.phi(c.cone + 1) - p.phi(c.cone)));
}
Eigen::Vector3d field_3d(const double* u, double lr, double lt, double lp) {
  const auto w = formation::multi_affine_weights_3d(lr, lt, lp);
  Eigen::Vector3d s = Eigen::Vector3d::Zero();
  for (int m = 0; m < 8; ++m) s += w[static_cast<std::size_t>(m)] * Eigen::Vector3d(u[3 * m], u[3 * m + 1], u[3 * m + 2]);
  return s;
}
int spherical_cell_number(const SphericalPartition& p, const SphericalCellIndex& c) {
  return ((c.ring - 1) * p.sectors() + (c.sector - 1)) * p.cones() + (c.cone - 1);
}

void spherical_figures(const flight::FormationGains& f, std::vector<FlightFigure>& out) {
  const SphericalPartition p(f.R_m, f.n_r, f.n_theta, f.n_phi, formation::parse_count_convention(f.convention));
  if (p.cell_count() != f.cells) throw std::invalid_argument("formation figures: the partition has " + std::to_string(p.cell_count()) +
                                                             " cells, the vertex table " + std::to_string(f.cells));
  const Projections v{p, (p.cones() + 1) / 2, p.theta(1) + 0.5 * (p.theta(2) - p.theta(1))};
  const double ppm = pixels_per_metre(p.horizon_radius(), figure_size(1, 2).height), dr = p.r(2) - p.r(1);
  const std::string top_what = "top view of cone k = " + std::to_string(v.cone) + " (phi " + fixed(p.phi(v.cone) * 180 / M_PI, 3) + "-" +
                               fixed(p.phi(v.cone + 1) * 180 / M_PI, 3) + " deg from up)";
  const std::string side_what = "side view of the meridian half-plane through sector 1";
  {
    Panel top = top_panel(v, top_what + "; labels i,j");
    Panel side = side_panel(v, side_what + "; labels i,k");
    const double s = std::sin(v.phi_mid());
    for (int i = 1; i <= p.rings(); ++i) {
      const double mid = p.r(i) + 0.5 * dr;
      for (int j = 1; j <= p.sectors(); ++j) {
        const Eigen::Vector3d c = spherical_point(p, {i, j, v.cone}, 0.5, 0.5, 0.5);
        note_if_it_fits(top, plotted(c.head<2>()), std::to_string(i) + "," + std::to_string(j), mid * s * (p.theta(2) - p.theta(1)), dr * s, ppm);
      }
      for (int k = 1; k <= p.cones(); ++k) {
        const double ph = p.phi(k) + 0.5 * (p.phi(k + 1) - p.phi(k));
        note_if_it_fits(side, Eigen::Vector2d(mid * std::sin(ph), mid * std::cos(ph)), std::to_string(i) + "," + std::to_string(k), mid * (p.phi(2) - p.phi(1)), dr, ppm);
      }
    }
    out.push_back({"formation_partition.png", "the spherical partition in two projections with its cell labels", {top, side}, 1, 2});
  }
  for (std::size_t l = 0; l < f.labels.size(); ++l) {
    Panel top = top_panel(v, label_title(f, l) + "; arrows 0.8 x ring width at v_max");
    Panel side = side_panel(v, f.labels[l] + " in the " + side_what);
    Series top_field = arrows(kFieldArrowColour, "u(centre), horizontal"), side_field = arrows(kFieldArrowColour, "u(centre), in plane");
    // One arrow per cell (at its centre): 3-D cells are small in a projection.
    const double scale = 0.8 * dr / f.v_max_m_s;
    const std::array<std::pair<double, double>, 1> at = {{{0.5, 0.5}}};
    for (int i = 1; i <= p.rings(); ++i) {
      for (int j = 1; j <= p.sectors(); ++j)
        if (const double* u = entry_values(f, spherical_cell_number(p, {i, j, v.cone}), l))
          for (const auto& [a, b] : at) {
            const Eigen::Vector3d x = spherical_point(p, {i, j, v.cone}, a, b, 0.5), w = field_3d(u, a, b, 0.5);
            add_arrow(top_field, plotted(x.head<2>()), plotted(scale * w.head<2>()));
          }
      for (int k = 1; k <= p.cones(); ++k)
        if (const double* u = entry_values(f, spherical_cell_number(p, {i, 1, k}), l))
          for (const auto& [a, b] : at) {
            const Eigen::Vector3d x = spherical_point(p, {i, 1, k}, a, 0.5, b), w = field_3d(u, a, 0.5, b);
            const Eigen::Vector2d e_rho(std::cos(v.theta), std::sin(v.theta));
            // The side view: (horizontal distance, up).
            add_arrow(side_field, Eigen::Vector2d(e_rho.dot(x.head<2>()), -x.z()), scale * Eigen::Vector2d(e_rho.dot(w.head<2>()), -w.z()));
          }
    }
    top.series.push_back(std::move(top_field));
    side.series.push_back(std::move(side_field));
    out.push_back({"formation_field_" + std::to_string(l) + ".png", "label " + f.labels[l] + ": the field in both projections", {top, side}, 1, 2});
  }
}

}  // namespace

std::vector<FlightFigure> formation_figure_set(const flight::FormationGains& f) {
  if (f.labels.empty() || f.cells <= 0 || f.entry_of.size() != static_cast<std::size_t>(f.cells) * f.labels.size())
    throw std::invalid_argument("formation figures: the vertex table's entry_of does not cover cells x labels");
  if (!(f.v_max_m_s > 0)) throw std::invalid_argument("formation figures: velocity bound v_max must be positive");
  std::vector<FlightFigure> out;
  if (f.spherical) spherical_figures(f, out);
  else polar_figures(f, out);
  return out;
}

std::vector<FigureFile> formation_figures(const flight::FormationGains& f, const std::string& dir, const FigureFormats& formats) {
  std::filesystem::create_directories(dir);
  std::vector<FigureFile> written;
  for (const FlightFigure& fig : formation_figure_set(f)) {
    const cv::Size size = figure_size(fig.rows, fig.cols);
    for (const std::string& file : save_figure(dir + "/" + figure_stem(fig.file), fig.panels, fig.rows, fig.cols, size.width, size.height, formats))
      written.push_back({file, fig.what});
  }
  return written;
}

}  // namespace hfc::plots
